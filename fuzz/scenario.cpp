// Fuzz target "scenario": the scenario reader, ParseScenario() (TOML, then the model's muParser
// expressions, the simulation settings and the controllers' tables), then, for a scenario it
// accepts, one evaluation of the model at (t0, x0): the SDC matrices A, B, Q, R and the plant
// f(x0) + g(x0) u, and its controllers built. No simulation: every execution stays far below
// libFuzzer's 1 s timeout.
#include <sdre/control/registry.hpp>
#include <sdre/io/scenario.hpp>
#include <sdre/model/model.hpp>

#include <Eigen/Dense>
#include <cstddef>
#include <cstdint>
#include <new>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "fuzz_contract.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::optional<sdre::Scenario> s;
  try {
    s = sdre::ParseScenario(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.toml");
  } catch (const std::invalid_argument&) {  // ScenarioError: the file is refused, with a message
    return 0;
  } catch (const std::bad_alloc&) {
    return 0;
  }
  // An accepted scenario's model evaluates without errors (expression_model.hpp: every expression
  // is checked when it is read): nothing is caught from here on.
  sdre::ModelEvaluator ev(s->model);
  sdre::fuzz::FuzzCheck(s->sim.x0.size() == ev.num_states(), "ParseScenario accepted an x0 of the wrong size");
  const sdre::SdcMatrices& sdc = ev.Sdc(s->sim.t0, s->sim.x0);
  sdre::fuzz::FuzzCheck(sdc.AllFinite(), "ParseScenario accepted SDC matrices that are not finite at x0");
  const Eigen::VectorXd u = Eigen::VectorXd::Ones(ev.num_inputs());
  Eigen::VectorXd dx(ev.num_states());
  ev.PlantRhs(s->sim.t0, s->sim.x0, sdc, u, dx);
  // Its controllers are valid and can be built (nothing computed: a gain of IRL-SDRE may take
  // longer than an execution should).
  sdre::fuzz::FuzzCheck(!s->controllers.empty(), "ParseScenario accepted a scenario without controllers");
  for (const sdre::ControllerSpec& spec : s->controllers) {
    std::string why;
    sdre::fuzz::FuzzCheck(sdre::IsValid(spec, ev.num_states(), &why), "ParseScenario accepted an invalid controller");
    sdre::fuzz::FuzzCheck(sdre::MakeController(spec, s->model) != nullptr, "MakeController gave no controller");
  }
  return 0;
}
