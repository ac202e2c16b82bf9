// Models are values and simulations share nothing mutable: the same scenario run on two threads at
// once gives the bits it gives on one. CI runs these under ThreadSanitizer (preset tsan).
#include <sdre/io/scenario.hpp>
#include <sdre/io/expression_model.hpp>
#include <sdre/sim/simulate.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

namespace sdre {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> ShippedScenarios() {
  std::vector<fs::path> out;
  for (const auto& entry : fs::directory_iterator(SDRE_SCENARIO_DIR))
    if (entry.path().extension() == ".toml") out.push_back(entry.path());
  std::sort(out.begin(), out.end());
  return out;
}

// Equal to the bit (time_s aside, which is a measurement).
void ExpectSameRun(const sdre::Run& a, const sdre::Run& b) {
  EXPECT_EQ(a.controller, b.controller);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.cause, b.cause);
  EXPECT_EQ(a.message, b.message);
  ASSERT_EQ(a.t, b.t) << a.controller;
  ASSERT_EQ(a.x.size(), b.x.size());
  EXPECT_TRUE(std::equal(a.x.data(), a.x.data() + a.x.size() * a.x.stride(), b.x.data())) << a.controller;
  EXPECT_TRUE(std::equal(a.u.data(), a.u.data() + a.u.size() * a.u.stride(), b.u.data())) << a.controller;
  EXPECT_TRUE(std::equal(a.K.data(), a.K.data() + a.K.size() * a.K.stride(), b.K.data())) << a.controller;
  // NaN != NaN, and text rounds: compare the costs' bits as bits.
  EXPECT_EQ(std::bit_cast<std::uint64_t>(a.cost_trapz), std::bit_cast<std::uint64_t>(b.cost_trapz)) << a.controller;
  EXPECT_EQ(std::bit_cast<std::uint64_t>(a.cost), std::bit_cast<std::uint64_t>(b.cost)) << a.controller;
  EXPECT_EQ(std::bit_cast<std::uint64_t>(a.cost_check), std::bit_cast<std::uint64_t>(b.cost_check)) << a.controller;
  EXPECT_EQ(std::bit_cast<std::uint64_t>(a.cost_error_estimate), std::bit_cast<std::uint64_t>(b.cost_error_estimate))
      << a.controller;
  EXPECT_EQ(a.stats.rhs_evaluations, b.stats.rhs_evaluations);
  EXPECT_EQ(a.stats.gain_updates, b.stats.gain_updates);
  ASSERT_EQ(a.diagnostics.size(), b.diagnostics.size());
  for (std::size_t i = 0; i < a.diagnostics.size(); ++i) {
    EXPECT_EQ(a.diagnostics[i].name, b.diagnostics[i].name);
    EXPECT_EQ(a.diagnostics[i].value, b.diagnostics[i].value);
  }
  EXPECT_EQ(a.warnings, b.warnings);
}

TEST(Threads, EveryShippedScenarioGivesTheSameBitsOnTwoThreads) {
  const std::vector<fs::path> files = ShippedScenarios();
  ASSERT_GE(files.size(), 6u);
  for (const fs::path& file : files) {
    SCOPED_TRACE(file.filename().string());
    const Scenario sc = LoadScenario(file);  // one model, shared by both threads
    const std::vector<sdre::Run> alone = RunScenario(sc);
    std::vector<sdre::Run> first, second;
    std::thread a([&] { first = RunScenario(sc); });
    std::thread b([&] {
      const Scenario copy = sc;  // and a copy of it, used at the same time
      second = RunScenario(copy);
    });
    a.join();
    b.join();
    ASSERT_EQ(first.size(), alone.size());
    ASSERT_EQ(second.size(), alone.size());
    for (std::size_t i = 0; i < alone.size(); ++i) {
      ExpectSameRun(first[i], alone[i]);
      ExpectSameRun(second[i], alone[i]);
    }
  }
}

// The case that used to race: two threads, each with its own copy of the paper's A(x) as an
// expression model, evaluated 200,000 times each; the sums must be those of one thread.
TEST(Threads, ExpressionModelCopiesEvaluateIndependently) {
  const Model model = BuiltinPaperScenario().model;
  auto sum = [](const Model& m, double shift) {
    ModelEvaluator ev(m);
    double s = 0.0;
    Eigen::Vector2d x;
    for (int k = 0; k < 200000; ++k) {
      x << std::sin(k * 1e-3) + shift, std::cos(k * 7e-4);
      const SdcMatrices& sdc = ev.Sdc(0.0, x);
      s += sdc.A(0, 0) + 3.0 * sdc.A(1, 0);
    }
    return s;
  };
  const double want_a = sum(model, 0.0), want_b = sum(model, 0.5);
  double got_a = 0.0, got_b = 0.0;
  const Model copy_a = model, copy_b = model;
  std::thread ta([&] { got_a = sum(copy_a, 0.0); });
  std::thread tb([&] { got_b = sum(copy_b, 0.5); });
  ta.join();
  tb.join();
  EXPECT_EQ(got_a, want_a);
  EXPECT_EQ(got_b, want_b);
}

}  // namespace
}  // namespace sdre
