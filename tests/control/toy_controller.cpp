// A controller from outside the library, added the way docs/architecture.md says any controller
// is: this one file, whose last line registers it. Linked into the test tool `sdre_toy` (the
// tool's own objects plus this file) and the test Python module (python/src's objects plus this
// file), it runs through `sdre run`, `sdre sweep` and sdre.simulate with nothing else changed
// (tests/control/toy_controller_test.py checks its costs against the closed form).
//
// The law: a constant gain u = -k x, the same k on every state and input (K = k * ones(m, n)),
// k from the scenario table's `gain` or the flag --toy-gain.

#include <sdre/control/controller_registrar.hpp>

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace sdre_toy {

struct ToySpec {
  static constexpr std::string_view kName = "toy";
  static constexpr std::string_view kSummary = "a test's constant gain u = -k x (tests/control/toy_controller.cpp)";
  static constexpr bool kHasP = false;
  static constexpr bool kSolvesPerRequest = false;  // K is a constant: no work per request
  static std::vector<std::string> Keys() { return {"gain"}; }
  static ToySpec Read(const sdre::SettingsTable& t, int) {
    ToySpec s;
    if (t.Has("gain")) s.gain = t.Number("gain");
    std::string why;
    if (!s.IsValid(0, &why)) t.Fail("gain", why);
    return s;
  }
  bool IsValid(int, std::string* why) const {
    if (std::isfinite(gain)) return true;
    if (why != nullptr) *why = "gain must be finite";
    return false;
  }
  static std::vector<sdre::ControllerFlag> Flags() {
    return {{"--toy-gain", "toy: the constant gain k of u = -k x", sdre::ControllerFlagKind::kNumber}};
  }
  void ApplyFlags(const sdre::ControllerFlagValues& values, int) {
    for (const auto& [flag, text] : values) gain = std::stod(text);
  }

  double gain = 1.0;
};

class ToyController final : public sdre::Controller {
 public:
  explicit ToyController(double gain) : gain_(gain) {}
  void Compute(double, const Eigen::Ref<const Eigen::VectorXd>&, const sdre::SdcMatrices&, sdre::GainOutput& out) override {
    out.K.setConstant(gain_);
    out.status = sdre::GainStatus::kOk;
  }
  bool ConstantGain() const override { return true; }
  sdre::ControllerReport Report() const override {
    sdre::ControllerReport r;
    r.values.push_back({"toy_gain", gain_, false, true});
    return r;
  }

 private:
  double gain_;
};

std::unique_ptr<sdre::Controller> MakeController(const ToySpec& spec, const sdre::Model& model) {
  model.Validate();
  std::string why;
  if (!spec.IsValid(model.num_states, &why)) throw std::invalid_argument("toy controller: " + why);
  return std::make_unique<ToyController>(spec.gain);
}

std::vector<sdre::SpecOption> SpecOptions(const ToySpec& spec) { return {{"gain", spec.gain}}; }

const sdre::ControllerRegistrar<ToySpec> kRegistered;  // the one registry line

}  // namespace sdre_toy
