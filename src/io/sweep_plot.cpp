// The figures of a sweep (WriteSweepFigures, sdre/io/sweep.hpp), drawn by gnuplot through
// detail::DrawGnuplotFigures (plot.cpp): region-of-attraction maps, cost maps, line plots.
#include <sdre/io/number_format.hpp>
#include <sdre/io/plot.hpp>
#include <sdre/io/sweep.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace sdre {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The outcomes in legend order, with colours (Okabe and Ito, colour-blind safe; grey for points
/// that did not run).
struct Category {
  const char* outcome;
  unsigned rgb;
};
constexpr std::array<Category, 9> kCategories = {{{"regulated", 0x009E73},
                                                  {"converging", 0x56B4E9},
                                                  {"not_regulated", 0xE69F00},
                                                  {"diverged", 0xD55E00},
                                                  {"tolerance_not_met", 0xF0E442},
                                                  {"integration_failed", 0xCC79A7},
                                                  {"controller_failed", 0x000000},
                                                  {"invalid_point", 0x999999},
                                                  {"not_run", 0xDDDDDD}}};

std::size_t CategoryOf(const std::string& outcome) {
  for (std::size_t k = 0; k < kCategories.size(); ++k)
    if (outcome == kCategories[k].outcome) return k;
  return kCategories.size() - 1;
}

void Append(std::string* out, double v) { AppendNumber(*out, v, number_format::kPlot); }

/// "[lo:hi]" of a gnuplot range.
std::string RangeText(double lo, double hi) {
  return "[" + FormatNumber(lo, number_format::kPlotCommand) + ":" + FormatNumber(hi, number_format::kPlotCommand) + "]";
}

/// The half step of a grid axis (so that image pixels are centred on the points), 0.5 for one value.
double HalfStep(const SweepAxis& a) {
  return a.values.size() > 1 ? 0.5 * (a.values.back() - a.values.front()) / static_cast<double>(a.values.size() - 1)
                             : 0.5;
}

std::string Range(const SweepAxis& a, bool image) {
  const double lo = a.values.empty() ? 0.0 : *std::min_element(a.values.begin(), a.values.end());
  const double hi = a.values.empty() ? 1.0 : *std::max_element(a.values.begin(), a.values.end());
  const double pad = image ? HalfStep(a) : (hi > lo ? 0.03 * (hi - lo) : 0.5);
  return RangeText(lo - pad, hi + pad);
}

/// What the figures need of the scenario beside the plan and the rows.
struct SweepView {
  const SweepResult& r;
  const SweepPlan& plan;
  const Model& model;
  std::string scenario;
  const PlotOptions& options;
};

/// An axis's label: a state's is the scenario's label of it (with its unit) as the initial state.
std::string Label(const SweepView& v, std::size_t i) {
  const SweepAxis& a = v.plan.axes[i];
  if (a.kind == SweepAxis::Kind::kState && a.state >= 0 && a.state < v.model.num_states)
    return "initial " + v.model.StateLabels()[static_cast<std::size_t>(a.state)];
  return a.kind == SweepAxis::Kind::kConstant ? a.name + " (constant)" : std::string("IRL seed");
}

double Span(const SweepAxis& a) {
  if (a.values.empty()) return 0.0;
  return *std::max_element(a.values.begin(), a.values.end()) - *std::min_element(a.values.begin(), a.values.end());
}

/// Equal scaling of a map's axes only where it means something: two states of one unit (a
/// distance against a distance) over spans within a factor kEqualScaleRatio; else a square plot
/// area with each axis over its own range (mm against mm/s would be a sliver scaled equally).
constexpr double kEqualScaleRatio = 3.0;
std::string Aspect(const SweepView& v, std::size_t i, std::size_t j) {
  const SweepAxis& a = v.plan.axes[i];
  const SweepAxis& b = v.plan.axes[j];
  const auto labels = v.model.StateLabels();
  const auto is_state = [&v](const SweepAxis& x) {
    return x.kind == SweepAxis::Kind::kState && x.state >= 0 && x.state < v.model.num_states;
  };
  if (is_state(a) && is_state(b) &&
      detail::LabelUnit(labels[static_cast<std::size_t>(a.state)]) == detail::LabelUnit(labels[static_cast<std::size_t>(b.state)])) {
    const double sa = Span(a), sb = Span(b);
    if (sa > 0.0 && sb > 0.0 && std::max(sa, sb) < kEqualScaleRatio * std::min(sa, sb)) return "set size ratio -1\n";
  }
  return "set size square\n";
}

/// The points of a 2-D view: all points (samples), or the grid points whose other axes sit at the
/// value nearest the nominal one.
std::vector<std::size_t> SlicePoints(const SweepResult& r, const SweepPlan& plan, const std::vector<double>& nominal,
                                     std::size_t i, std::size_t j) {
  std::vector<double> fixed(plan.axes.size(), kNaN);
  for (std::size_t k = 0; k < plan.axes.size(); ++k) {
    if (k == i || k == j) continue;
    const bool sampled = plan.samples > 0 && plan.axes[k].kind != SweepAxis::Kind::kSeed;
    if (sampled) continue;  // samples: projected
    double best = plan.axes[k].values.front();
    for (double v : plan.axes[k].values)
      if (std::abs(v - nominal[k]) < std::abs(best - nominal[k])) best = v;
    fixed[k] = best;
  }
  std::vector<std::size_t> out;
  for (std::size_t p = 0; p < r.points.size(); ++p) {
    if (r.points[p].size() != plan.axes.size()) continue;  // not filled in (another rank's)
    bool in = true;
    for (std::size_t k = 0; k < plan.axes.size() && in; ++k)
      if (!std::isnan(fixed[k]) && r.points[p][k] != fixed[k]) in = false;
    if (in) out.push_back(p);
  }
  return out;
}

std::string SliceTitle(const SweepPlan& plan, const SweepResult& r, const std::vector<std::size_t>& pts, std::size_t i,
                       std::size_t j) {
  std::string fixed;
  if (pts.empty()) return fixed;
  for (std::size_t k = 0; k < plan.axes.size(); ++k) {
    if (k == i || k == j) continue;
    if (plan.samples > 0 && plan.axes[k].kind != SweepAxis::Kind::kSeed) {
      fixed += (fixed.empty() ? "" : ", ") + plan.axes[k].name + " projected";
      continue;
    }
    fixed += (fixed.empty() ? "" : ", ") + plan.axes[k].name + " = " + FormatNumber(r.points[pts.front()][k], number_format::kShort);
  }
  return fixed.empty() ? fixed : " (" + fixed + ")";
}

detail::GnuplotFigure MapFigure(const SweepView& v, std::size_t c, std::size_t i, std::size_t j,
                                const std::vector<std::size_t>& pts, const std::string& stem) {
  const SweepResult& r = v.r;
  const SweepPlan& plan = v.plan;
  const PlotOptions& options = v.options;
  const std::string& scenario = v.scenario;
  const std::size_t nc = r.controllers.size();
  const bool image = plan.samples == 0 || (plan.axes[i].kind == SweepAxis::Kind::kSeed && plan.axes[j].kind == SweepAxis::Kind::kSeed);
  std::array<std::size_t, kCategories.size()> count{};
  detail::GnuplotFigure f;
  f.stem = stem;
  f.height_px = options.width_px;
  f.data = "$map << EOD\n";
  for (std::size_t p : pts) {
    const std::size_t k = CategoryOf(r.rows[p * nc + c].outcome);
    ++count[k];
    const unsigned rgb = kCategories[k].rgb;
    Append(&f.data, r.points[p][i]);
    f.data += ' ';
    Append(&f.data, r.points[p][j]);
    f.data += fmt::format(" {} {} {} {}\n", (rgb >> 16) & 0xFF, (rgb >> 8) & 0xFF, rgb & 0xFF, rgb);
  }
  f.data += "EOD\n";
  const std::size_t regulated = count[0];
  if (options.title)
    f.body += "set title " +
            detail::GnuplotString(fmt::format("{}: {}, region of attraction{}\n{} of {} points regulated ({:.1f} %)",
                                              scenario, r.controllers[c], SliceTitle(plan, r, pts, i, j), regulated,
                                              pts.size(), pts.empty() ? 0.0 : 100.0 * regulated / pts.size())) +
            "\n";
  f.body += "set xlabel " + detail::GnuplotString(Label(v, i)) + "\nset ylabel " +
            detail::GnuplotString(Label(v, j)) + "\n";
  f.body += "set xrange " + Range(plan.axes[i], image) + "\nset yrange " + Range(plan.axes[j], image) + "\n";
  f.body += "set key below box\n" + Aspect(v, i, j) + "unset colorbox\nset bmargin 6\n";
  f.body += image ? "plot $map using 1:2:3:4:5 with rgbimage notitle" : "plot $map using 1:2:6 with points pt 7 ps 0.6 lc rgb variable notitle";
  for (std::size_t k = 0; k < kCategories.size(); ++k)
    if (count[k] > 0)
      f.body += fmt::format(", \\\n  keyentry with boxes fill solid border lc rgb '#555555' fc rgb '#{:06X}' title {}",
                            kCategories[k].rgb, detail::GnuplotString(fmt::format("{} ({})", kCategories[k].outcome, count[k])));
  f.body += "\n";
  return f;
}

detail::GnuplotFigure CostMapFigure(const SweepView& v, std::size_t c, std::size_t i, std::size_t j,
                                    const std::vector<std::size_t>& pts, const std::string& stem) {
  const SweepResult& r = v.r;
  const SweepPlan& plan = v.plan;
  const PlotOptions& options = v.options;
  const std::string& scenario = v.scenario;
  const std::size_t nc = r.controllers.size();
  const bool image = plan.samples == 0;
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  for (std::size_t p : pts) {
    const SweepRow& row = r.rows[p * nc + c];
    if (row.outcome == "regulated" && std::isfinite(row.cost) && row.cost > 0.0) {
      lo = std::min(lo, row.cost);
      hi = std::max(hi, row.cost);
    }
  }
  const bool log = hi > 0.0 && hi > 100.0 * lo;
  detail::GnuplotFigure f;
  f.stem = stem;
  f.height_px = options.width_px * 4 / 5;
  f.data = "$cost << EOD\n";
  for (std::size_t p : pts) {
    const SweepRow& row = r.rows[p * nc + c];
    double v = row.outcome == "regulated" && std::isfinite(row.cost) ? row.cost : kNaN;
    if (log && v <= 0.0) v = lo;  // the origin itself: the least colour
    Append(&f.data, r.points[p][i]);
    f.data += ' ';
    Append(&f.data, r.points[p][j]);
    f.data += ' ';
    Append(&f.data, v);
    f.data += '\n';
  }
  f.data += "EOD\n";
  if (options.title)
    f.body += "set title " +
            detail::GnuplotString(fmt::format("{}: {}, cost J from each initial point{}\nregulated points only (blank: not regulated)",
                                              scenario, r.controllers[c], SliceTitle(plan, r, pts, i, j))) +
            "\n";
  f.body += "set xlabel " + detail::GnuplotString(Label(v, i)) + "\nset ylabel " +
            detail::GnuplotString(Label(v, j)) + "\n";
  f.body += "set xrange " + Range(plan.axes[i], image) + "\nset yrange " + Range(plan.axes[j], image) + "\n";
  f.body += Aspect(v, i, j) + "set palette defined (0 '#440154', 1 '#3B528B', 2 '#21918C', 3 '#5EC962', 4 '#FDE725')\n";
  f.body += std::string("set cblabel ") + (log ? "\"cost J (log scale)\"\nset logscale cb\n" : "\"cost J\"\n");
  f.body += image ? "plot $cost using 1:2:3 with image notitle\n" : "plot $cost using 1:2:3 with points pt 7 ps 0.6 lc palette notitle\n";
  return f;
}

detail::GnuplotFigure LineFigure(const SweepView& v, std::size_t i, const std::vector<std::size_t>& pts,
                                 const std::string& stem) {
  const SweepResult& r = v.r;
  const SweepPlan& plan = v.plan;
  const PlotOptions& options = v.options;
  const std::string& scenario = v.scenario;
  const std::size_t nc = r.controllers.size();
  constexpr std::array<const char*, 7> kColors = {"#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000"};
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t p : pts)
    for (std::size_t c = 0; c < nc; ++c) {
      const SweepRow& row = r.rows[p * nc + c];
      if (row.outcome == "regulated" && std::isfinite(row.cost)) {
        lo = std::min(lo, row.cost);
        hi = std::max(hi, row.cost);
      }
    }
  if (!(lo <= hi)) lo = 0.0, hi = 1.0;
  const double span = hi > lo ? hi - lo : std::max(1.0, std::abs(hi));
  const double bottom = lo - 0.12 * span, top = hi + 0.05 * span, mark = lo - 0.07 * span;
  const bool sampled = plan.samples > 0;
  std::vector<std::size_t> order = pts;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return r.points[a][i] < r.points[b][i]; });
  detail::GnuplotFigure f;
  f.stem = stem;
  f.height_px = options.height_px * 3 / 5;
  std::string plot = "plot ";
  for (std::size_t c = 0; c < nc; ++c) {
    const std::string block = fmt::format("$c{}", c);
    f.data += block + " << EOD\n";
    std::size_t regulated = 0, failed = 0, converging = 0;
    for (std::size_t p : order) {
      const SweepRow& row = r.rows[p * nc + c];
      const bool ok = row.outcome == "regulated" && std::isfinite(row.cost);
      regulated += ok;
      failed += !ok;
      converging += row.outcome == "converging";
      Append(&f.data, r.points[p][i]);
      f.data += ' ';
      Append(&f.data, ok ? row.cost : kNaN);
      f.data += ' ';
      Append(&f.data, ok ? kNaN : mark);
      f.data += '\n';
    }
    f.data += "EOD\n";
    const char* color = kColors[c % kColors.size()];
    plot += fmt::format("{}{} using 1:2 with {} lw 2 lc rgb '{}' title {}", c ? ", \\\n  " : "", block,
                        sampled || plan.axes[i].kind == SweepAxis::Kind::kSeed ? "points pt 7 ps 0.7" : "linespoints pt 7 ps 0.5",
                        color, detail::GnuplotString(fmt::format("{}: cost J ({} regulated)", r.controllers[c], regulated)));
    if (failed > 0)
      plot += fmt::format(", \\\n  {} using 1:3 with points pt 2 ps 1 lc rgb '{}' title {}", block, color,
                          detail::GnuplotString(converging > 0 ? fmt::format("{}: not regulated ({}, {} still converging)",
                                                                             r.controllers[c], failed, converging)
                                                               : fmt::format("{}: not regulated ({})", r.controllers[c], failed)));
  }
  if (options.title)
    f.body += "set title " + detail::GnuplotString(fmt::format("{}: cost against {}{}", scenario, plan.axes[i].name,
                                                            SliceTitle(plan, r, pts, i, i))) + "\n";
  f.body += "set xlabel " + detail::GnuplotString(Label(v, i)) + "\nset ylabel \"cost J\"\n";
  f.body += "set xrange " + Range(plan.axes[i], false) + "\nset yrange " + RangeText(bottom, top) + "\n";
  f.body += "set grid\nset key outside bottom center horizontal\n" + plot + "\n";
  return f;
}

}  // namespace

std::vector<double> SweepNominal(const SweepPlan& plan, const Scenario& base) {
  std::vector<double> nominal;
  for (const SweepAxis& a : plan.axes) {
    double v = a.values.empty() ? 0.0 : a.values.front();
    if (a.kind == SweepAxis::Kind::kState && a.state >= 0 && a.state < base.sim.x0.size()) v = base.sim.x0(a.state);
    if (a.kind == SweepAxis::Kind::kConstant && base.constants.count(a.name)) v = base.constants.at(a.name);
    nominal.push_back(v);
  }
  return nominal;
}

namespace detail {

std::vector<GnuplotFigure> SweepFigures(const SweepResult& r, const SweepPlan& plan, const Scenario& base,
                                        const PlotOptions& options) {
  const std::vector<double> nominal = SweepNominal(plan, base);
  if (r.axis_names.size() != plan.axes.size())
    throw std::invalid_argument("WriteSweepFigures: the plan and the result do not match");
  const SweepView v{r, plan, base.model, base.name, options};
  std::vector<GnuplotFigure> figures;
  const std::size_t na = plan.axes.size(), nc = r.controllers.size();
  if (na == 1) {
    figures.push_back(LineFigure(v, 0, SlicePoints(r, plan, nominal, 0, 0), "cost"));
    return figures;
  }
  // Every pair of axes: all of them up to 4 axes (6 pairs), else the pairs of the first four.
  const std::size_t shown = std::min<std::size_t>(na, 4);
  for (std::size_t i = 0; i < shown; ++i)
    for (std::size_t j = i + 1; j < shown; ++j) {
      const std::vector<std::size_t> pts = SlicePoints(r, plan, nominal, i, j);
      const std::string suffix = na == 2 ? std::string() : "_" + plan.axes[i].name + "_" + plan.axes[j].name;
      for (std::size_t c = 0; c < nc; ++c) {
        figures.push_back(MapFigure(v, c, i, j, pts, "roa_" + r.controllers[c] + suffix));
        figures.push_back(CostMapFigure(v, c, i, j, pts, "cost_" + r.controllers[c] + suffix));
      }
    }
  return figures;
}

}  // namespace detail

PlotResult WriteSweepFigures(const std::filesystem::path& dir, const SweepResult& r, const SweepPlan& plan,
                             const Scenario& base, const PlotOptions& options) {
  return detail::DrawGnuplotFigures(dir, detail::SweepFigures(r, plan, base, options), options);
}

}  // namespace sdre
