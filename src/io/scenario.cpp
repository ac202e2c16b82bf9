#include <sdre/io/scenario.hpp>

namespace sdre {

Scenario PaperScenario(std::uint64_t seed) {
  Scenario s;
  s.name = "paper";
  s.model = PaperModel();
  s.sim.x0 = Eigen::Vector2d(3.0, 1.0);
  s.sim.t0 = 0.0;
  s.sim.t_final = 10.0;
  s.sim.integrator = IntegratorKind::kOde45;
  IrlSdreSpec irl;
  irl.seed = seed;
  irl.irl.rollouts = 15;  // the paper's M (scenarios/paper.toml says so too)
  s.controllers = {SdreSpec{}, irl, UncontrolledSpec{}};
  return s;
}

Scenario BuiltinPaperScenario() { return ParseScenario(BuiltinPaperScenarioToml(), "paper.toml (built in)"); }

std::vector<Run> RunScenario(const Scenario& scenario, int repeats) {
  std::vector<Run> runs;
  runs.reserve(scenario.controllers.size());
  for (const ControllerSpec& spec : scenario.controllers)
    runs.push_back(SimulateTimed(scenario.model, spec, scenario.sim, repeats));
  return runs;
}

}  // namespace sdre
