// The registry's hooks (control/registry.hpp, controller_registrar.hpp): what sim, io and the
// tools ask a controller instead of naming it, and a spec type made an entry without being an
// alternative of the variant (a RegisteredSpec), as a controller from outside the library is.
// (The toy controller's end-to-end test is toy_controller_test.py.)
#include <sdre/control/controller_registrar.hpp>
#include <sdre/control/registry.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace sdre {
namespace {

using testing::HasSubstr;

TEST(ControllerRegistry, OnlyIrlSdreHasASeedAndTheSeedHooksSetIt) {
  ControllerSpec irl = IrlSdreSpec{}, sdre = SdreSpec{}, none = UncontrolledSpec{};
  ASSERT_TRUE(SeedOf(irl).has_value());
  EXPECT_EQ(*SeedOf(irl), IrlSdreSpec{}.seed);
  EXPECT_TRUE(SetSeed(irl, 42));
  EXPECT_EQ(std::get<IrlSdreSpec>(irl).seed, 42u);
  EXPECT_FALSE(SeedOf(sdre).has_value());
  EXPECT_FALSE(SetSeed(sdre, 42));
  EXPECT_FALSE(SetSeed(none, 42));
  EXPECT_EQ(ControllerNamesWhere([](const ControllerEntry& e) { return e.seed != nullptr; }), "irl_sdre");
}

TEST(ControllerRegistry, FlagsOfEachController) {
  const ControllerEntry& irl = *FindController("irl_sdre");
  const ControllerEntry& none = *FindController("uncontrolled");
  const ControllerEntry& sdre = *FindController("sdre");
  EXPECT_TRUE(irl.noisy_gain && irl.solves_per_request && !irl.baseline);
  EXPECT_EQ(irl.variant_label, "learner");
  EXPECT_EQ(irl.default_variant, "paper");
  ASSERT_NE(irl.check_inputs, nullptr);
  EXPECT_TRUE(none.baseline && !none.solves_per_request && !none.noisy_gain);
  EXPECT_TRUE(!sdre.baseline && sdre.solves_per_request && !sdre.noisy_gain && sdre.flags.empty());
  std::vector<std::string> flags;
  for (const ControllerFlag& f : irl.flags) flags.push_back(f.name);
  EXPECT_EQ(flags, (std::vector<std::string>{"--learner", "--irl-iterations", "--irl-tolerance"}));
}

// The command line's --learner / --irl-iterations / --irl-tolerance, applied by irl_sdre itself.
TEST(ControllerRegistry, IrlSdreAppliesItsOwnFlags) {
  std::vector<ControllerSpec> specs = {SdreSpec{}, IrlSdreSpec{}, IrlSdreSpec{}};
  ApplyControllerFlags(specs, {{"--irl-iterations", "5"}, {"--learner", "model_free"}}, 2);
  for (int i : {1, 2}) {
    const auto& irl = std::get<IrlSdreSpec>(specs[static_cast<std::size_t>(i)]);
    EXPECT_EQ(irl.learner, IrlLearner::kModelFree);
    EXPECT_EQ(irl.rt.iterations, 5);
    EXPECT_EQ(irl.rt.tolerance, 0.0);
  }
  std::vector<ControllerSpec> paper = {IrlSdreSpec{}};
  ApplyControllerFlags(paper, {{"--irl-tolerance", "1e-6"}}, 2);
  EXPECT_EQ(std::get<IrlSdreSpec>(paper[0]).irl.tolerance, 1e-6);

  const auto message = [](std::vector<ControllerSpec> s, const ControllerFlagValues& v) {
    try {
      ApplyControllerFlags(s, v, 2);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message({SdreSpec{}}, {{"--learner", "known_b"}}), "--learner: the run has no irl_sdre controller");
  EXPECT_THAT(message({IrlSdreSpec{}}, {{"--learner", "nope"}}), HasSubstr("--learner: unknown learner \"nope\""));
  EXPECT_THAT(message({IrlSdreSpec{}}, {{"--irl-iterations", "3"}}), HasSubstr("--irl-iterations: a fixed count"));
  EXPECT_EQ(message({IrlSdreSpec{}}, {{"--learner", "known_b"}, {"--irl-iterations", "0"}}),
            "--irl-iterations: iterations must be >= 1, got 0");  // the flag at fault, not the first given
}

// A spec type outside the variant: an entry made by MakeControllerEntry without registering it
// (registering would add it to every test's Controllers()).
struct OutsideSpec {
  static constexpr std::string_view kName = "outside";
  static constexpr std::string_view kSummary = "a spec from outside the variant";
  static constexpr bool kHasP = false;
  static std::vector<std::string> Keys() { return {"seed"}; }
  static OutsideSpec Read(const SettingsTable&, int) { return {}; }
  bool IsValid(int, std::string*) const { return true; }
  std::uint64_t seed = 7;
};
std::unique_ptr<Controller> MakeController(const OutsideSpec&, const Model&) { return nullptr; }
std::vector<SpecOption> SpecOptions(const OutsideSpec& s) { return {{"seed", s.seed}}; }

TEST(ControllerRegistry, ASpecOutsideTheVariantIsARegisteredSpecValue) {
  const ControllerEntry e = MakeControllerEntry<OutsideSpec>();
  EXPECT_EQ(e.name, "outside");
  ASSERT_TRUE(std::holds_alternative<RegisteredSpec>(e.defaults));
  EXPECT_EQ(ControllerName(e.defaults), "outside");
  ASSERT_NE(e.seed, nullptr);
  EXPECT_EQ(e.seed(e.defaults), 7u);
  // A copy shares the immutable value; a change makes a new one and leaves the copy alone.
  ControllerSpec changed = e.defaults;
  EXPECT_EQ(std::get<RegisteredSpec>(changed).value, std::get<RegisteredSpec>(e.defaults).value);
  e.set_seed(changed, 9);
  EXPECT_EQ(e.seed(changed), 9u);
  EXPECT_EQ(e.seed(e.defaults), 7u);
  const std::vector<SpecOption> options = SpecOptions(changed);
  ASSERT_EQ(options.size(), 1u);
  EXPECT_EQ(std::get<std::uint64_t>(options[0].value), 9u);
}

}  // namespace
}  // namespace sdre
