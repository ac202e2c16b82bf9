// The sweep's figures (WriteSweepFigures, src/io/sweep_plot.cpp) as scripts: map axes labelled
// with the scenario's state labels and units, and scaled equally only when that means something.
#include <sdre/io/scenario.hpp>
#include <sdre/io/sweep.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace sdre {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

SweepAxis StateAxis(const std::string& name, int state, double from, double to, int points) {
  SweepAxis a;
  a.kind = SweepAxis::Kind::kState;
  a.name = name;
  a.state = state;
  a.from = from;
  a.to = to;
  for (int k = 0; k < points; ++k) a.values.push_back(from + (to - from) * k / (points - 1));
  return a;
}

/// A 2-axis grid, every point regulated at a cost growing with the distance from the origin.
struct Sweep {
  SweepPlan plan;
  SweepResult result;
};
Sweep Grid(const SweepAxis& a, const SweepAxis& b) {
  Sweep s;
  s.plan.axes = {a, b};
  s.result.axis_names = {a.name, b.name};
  s.result.controllers = {"sdre"};
  for (const double x : a.values)
    for (const double y : b.values) {
      SweepRow row;
      row.point = s.result.points.size();
      row.controller = "sdre";
      row.status = row.outcome = "regulated";
      row.cost = row.cost_trapz = 1.0 + x * x + y * y;
      s.result.points.push_back({x, y});
      s.result.rows.push_back(row);
    }
  return s;
}

const detail::GnuplotFigure& Figure(const std::vector<detail::GnuplotFigure>& figures, const std::string& stem) {
  for (const auto& f : figures)
    if (f.stem == stem) return f;
  ADD_FAILURE() << "no figure " << stem;
  return figures.front();
}

Scenario Maglev() { return LoadScenario(std::string(SDRE_SCENARIO_DIR) + "/maglev_coil.toml"); }

// p in [-9, 9] mm against v in [-400, 400] mm/s: equal scaling made a sliver; each axis now spans
// its own range over a square plot area, labelled with the scenario's labels and units.
TEST(SweepPlotTest, MapsOfDifferentUnitsFillASquareWithTheScenariosLabels) {
  const Scenario base = Maglev();
  const Sweep s = Grid(StateAxis("p", 0, -9, 9, 5), StateAxis("v", 1, -400, 400, 5));
  const auto figures = detail::SweepFigures(s.result, s.plan, base, {});
  for (const char* stem : {"roa_sdre", "cost_sdre"}) {
    const std::string& body = Figure(figures, stem).body;
    EXPECT_THAT(body, Not(HasSubstr("set size ratio -1"))) << stem;
    EXPECT_THAT(body, HasSubstr("set size square")) << stem;
    EXPECT_THAT(body, HasSubstr("set xlabel \"initial ball position p [mm]\"")) << stem;
    EXPECT_THAT(body, HasSubstr("set ylabel \"initial ball velocity v [mm/s]\"")) << stem;
    EXPECT_THAT(body, Not(HasSubstr("(initial state)"))) << stem;
    // Each axis over its own grid (half a step of padding for the image's pixels).
    EXPECT_THAT(body, HasSubstr("set xrange [-11.25:11.25]")) << stem;
    EXPECT_THAT(body, HasSubstr("set yrange [-500:500]")) << stem;
  }
}

// Two states of one unit over spans within a factor 3 are a plane of one unit: scaled equally,
// as the paper's region of attraction over [-5, 5]^2 (unitless x1, x2) always was.
TEST(SweepPlotTest, StatesOfOneUnitAndSimilarSpansAreScaledEqually) {
  const Scenario paper = PaperScenario();
  const Sweep square = Grid(StateAxis("x1", 0, -5, 5, 5), StateAxis("x2", 1, -5, 5, 5));
  const std::string body = Figure(detail::SweepFigures(square.result, square.plan, paper, {}), "roa_sdre").body;
  EXPECT_THAT(body, HasSubstr("set size ratio -1"));
  EXPECT_THAT(body, HasSubstr("set xlabel \"initial x1\""));
  // The same unit over spans 100 times apart would be a sliver again: square.
  const Sweep thin = Grid(StateAxis("x1", 0, -5, 5, 5), StateAxis("x2", 1, -0.05, 0.05, 5));
  EXPECT_THAT(Figure(detail::SweepFigures(thin.result, thin.plan, paper, {}), "roa_sdre").body,
              HasSubstr("set size square"));
}

TEST(SweepPlotTest, TitlesCanBeLeftOutAndSizesFollowTheOptions) {
  const Sweep s = Grid(StateAxis("p", 0, -9, 9, 3), StateAxis("v", 1, -400, 400, 3));
  PlotOptions options;
  options.title = false;
  options.width_px = 640;
  for (const auto& f : detail::SweepFigures(s.result, s.plan, Maglev(), options)) {
    EXPECT_THAT(f.body, Not(HasSubstr("set title"))) << f.stem;
    EXPECT_EQ(f.height_px, f.stem.rfind("roa_", 0) == 0 ? 640 : 640 * 4 / 5) << f.stem;
  }
}

}  // namespace
}  // namespace sdre
