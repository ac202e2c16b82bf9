#include <sdre/io/plot.hpp>

#include <sdre/io/number_format.hpp>
#include <sdre/io/output.hpp>

#include <fmt/format.h>

#include "parallel.hpp"
#include "process.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <cmath>
#include <optional>
#include <fstream>
#include <limits>
#include <set>
#include <stdexcept>

namespace sdre {
namespace {

namespace fs = std::filesystem;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
/// A diverged run is cut where a state exceeds kViewRatio times its scale (CutDiverged()): wide
/// enough to show the escape starting, narrow enough to keep the early motion readable.
constexpr double kViewRatio = 10.0;
/// Colour-blind-safe palette (Okabe and Ito), cycled.
constexpr std::array<const char*, 7> kColors = {"#0072B2", "#D55E00", "#009E73", "#CC79A7",
                                                "#E69F00", "#56B4E9", "#000000"};

const char* Color(std::size_t i) { return kColors[i % kColors.size()]; }
/// gnuplot's dash types solid, dashed, dash-dot, dash-dot-dot, dotted: the dotted one, the
/// faintest, last (and the dotted lines of DivergedMarks() are thinner and vertical).
constexpr std::array<int, 5> kDashes = {1, 2, 4, 5, 3};
int DashType(std::size_t i) { return kDashes[i % kDashes.size()]; }

/// A gnuplot double-quoted string that prints `s` literally. The terminals are noenhanced, so
/// only the string syntax matters: \ and " are escaped, a newline becomes gnuplot's \n (a title
/// on two lines), other control characters a space, and a backquote its octal escape, because
/// gnuplot runs `...` inside double quotes as a shell command before it reads the string.
std::string Quoted(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '`') {
      out += "\\140";
    } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7F) {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out + "\"";
}

/// A gnuplot single-quoted string (no escapes; a quote is doubled), for file names.
std::string PathLiteral(const fs::path& p) {
  std::string out = "'";
  for (char c : p.string()) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

/// Appends a data value; gnuplot reads NaN as undefined and leaves the point out (breaking the line).
void AppendValue(std::string* out, double v, char separator = '\0') {
  if (separator != '\0') *out += separator;
  AppendNumber(*out, v, number_format::kPlot);
}

/// A number as the scripts' commands write it (a range's end, a position).
std::string PlotNumber(double v) { return FormatNumber(v, number_format::kPlotCommand); }

/// "[lo:hi]" of a gnuplot range.
std::string RangeText(double lo, double hi) { return "[" + PlotNumber(lo) + ":" + PlotNumber(hi) + "]"; }

/// One run of gnuplot with `arguments`, never through a shell, killed after the time limit.
detail::ProgramResult RunGnuplot(const PlotOptions& options, std::vector<std::string> arguments) {
  return detail::RunProgram({options.gnuplot, std::move(arguments), options.time_limit_s});
}

/// Range of finite values.
struct Range {
  double lo = kInf, hi = -kInf;
  void Add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  void Add(const Range& r) {
    Add(r.lo);
    Add(r.hi);
  }
  bool empty() const { return lo > hi; }
  /// The drawn axis: the range padded by 5 % of its span; a constant v (flat to 1e-9 of |v|) by 10 % of |v| (1 around
  /// 0, so that a signal in small units is not flattened by a pad of 1 in them); [-1, 1] when empty.
  std::pair<double, double> Bounds() const {
    if (empty()) return {-1.0, 1.0};
    const double span = hi - lo, size = std::max(std::abs(lo), std::abs(hi));
    // Flat to 1e-9 of its size counts as constant: a pad of 5 % of a smaller span would not
    // survive the 10 digits the range is printed with (gnuplot then sees an empty range).
    if (span <= 1e-9 * size || size == 0.0) {
      const double pad = size > 0.0 ? 0.1 * size : 1.0;
      return {lo - pad, hi + pad};
    }
    return {lo - 0.05 * span, hi + 0.05 * span};
  }
  /// Bounds() as gnuplot's "[lo:hi]".
  std::string Padded() const {
    const auto [a, b] = Bounds();
    return RangeText(a, b);
  }
  /// "[lo:hi]" exactly (a single point is widened by 1).
  std::string Exact() const {
    if (empty()) return "[0:1]";
    return hi > lo ? RangeText(lo, hi) : RangeText(lo, lo + 1.0);
  }
};

/// Ranges of a run's values, each in one unit: per state, per input, per input's row of K (the
/// row of u_i has u_i's unit over x_j's), of the accumulated cost and of ||x|| (positive values
/// only: it is drawn on a log axis).
struct DataRanges {
  std::vector<Range> state, input, gain;
  Range costs, norms;
  DataRanges(int n, int m) : state(static_cast<std::size_t>(n)), input(static_cast<std::size_t>(m)),
                             gain(static_cast<std::size_t>(m)) {}
};

/// One run prepared for plotting.
struct RunData {
  const Run* run = nullptr;
  std::string stem;           ///< file name without extension (the controller, made unique)
  std::string block;          ///< gnuplot data block name, "$run0", ...
  std::string marks;          ///< the block of the rows that carry point markers, "$mark0", ...
  std::string updates;        ///< the block of the gain update instants, "$upd0", ...; empty: none
  std::vector<double> cost;   ///< AccumulatedCost()
  std::vector<std::size_t> rows;  ///< detail::PlotRows()
  std::vector<double> update_marks;  ///< detail::UpdateMarks()
  bool diverged = false;
  bool regulated = false;  ///< status regulated: never cut, and sets the states' scales
  /// The rows from `cut` on do not set y ranges: a diverged run's from where it leaves the
  /// plot (CutDiverged()), the run's size otherwise.
  std::size_t cut = 0;
  int cut_state = -1;  ///< the state that left (-1: a non-finite state)
  double cut_bound = kNaN;  ///< the magnitude it passed
  Range t;
  DataRanges all{0, 0};   ///< over all points
  DataRanges view{0, 0};  ///< over the rows before `cut`
  bool cut_short() const { return cut < run->t.size(); }
};

/// ||x|| as drawn on the log axis: NaN (left out) unless positive and finite.
double DrawnNorm(const Eigen::VectorXd& x) {
  const double norm = x.norm();
  return std::isfinite(norm) && norm > 0.0 ? norm : kNaN;
}

void AddPoint(const Run& run, std::size_t k, double cost, DataRanges* r) {
  for (Eigen::Index i = 0; i < run.x[k].size(); ++i) r->state[static_cast<std::size_t>(i)].Add(run.x[k](i));
  for (Eigen::Index i = 0; i < run.u[k].size(); ++i) r->input[static_cast<std::size_t>(i)].Add(run.u[k](i));
  if (!run.K.empty())
    for (Eigen::Index i = 0; i < run.K[k].rows(); ++i)
      for (Eigen::Index j = 0; j < run.K[k].cols(); ++j) r->gain[static_cast<std::size_t>(i)].Add(run.K[k](i, j));
  r->costs.Add(cost);
  r->norms.Add(DrawnNorm(run.x[k]));
}

/// Point markers per curve: at kMarkers evenly spaced times, so that a grey print and curves
/// that coincide can be told apart. Run r of R has its markers shifted by (r + 1) / (R + 1) of a
/// spacing, so two coincident runs show their markers side by side.
constexpr int kMarkers = 8;

std::vector<std::size_t> MarkRows(const Run& run, const std::vector<std::size_t>& rows, std::size_t index,
                                  std::size_t count) {
  std::vector<std::size_t> marks;
  if (rows.empty()) return marks;
  const double t0 = run.t[rows.front()], span = run.t[rows.back()] - t0;
  if (!(span > 0.0)) return {rows.front()};
  const double phase = static_cast<double>(index + 1) / static_cast<double>(count + 1);
  for (int k = 0; k < kMarkers; ++k) {
    const double target = t0 + (k + phase) * span / kMarkers;
    auto it = std::lower_bound(rows.begin(), rows.end(), target,
                               [&run](std::size_t row, double t) { return run.t[row] < t; });
    if (it == rows.end()) --it;
    if (it != rows.begin() && target - run.t[*(it - 1)] < run.t[*it] - target) --it;
    if (marks.empty() || marks.back() != *it) marks.push_back(*it);
  }
  return marks;
}

RunData Prepare(const Model& model, const Run& run, std::size_t index) {
  const int n = model.num_states, m = model.num_inputs;
  const std::size_t points = run.t.size();
  if (run.x.size() != points || run.u.size() != points || (run.K.size() != points && !run.K.empty()))
    throw std::invalid_argument(fmt::format(
        "WriteFigures: run '{}' has {} times but {} states, {} inputs and {} gains", run.controller, points,
        run.x.size(), run.u.size(), run.K.size()));
  for (std::size_t k = 0; k < points; ++k) {
    if (run.x[k].size() != n || run.u[k].size() != m || (!run.K.empty() && (run.K[k].rows() != m || run.K[k].cols() != n)))
      throw std::invalid_argument(fmt::format(
          "WriteFigures: run '{}' point {}: x has {} entries, u {}, K is {}x{}; the model has n = {}, m = {}",
          run.controller, k, run.x[k].size(), run.u[k].size(), run.K.empty() ? 0 : run.K[k].rows(),
          run.K.empty() ? 0 : run.K[k].cols(), n, m));
  }
  RunData d;
  d.run = &run;
  d.block = fmt::format("$run{}", index);
  d.marks = fmt::format("$mark{}", index);
  d.cost = AccumulatedCost(model, run);
  d.rows = detail::PlotRows(run);
  d.update_marks = detail::UpdateMarks(run);
  if (!d.update_marks.empty()) d.updates = fmt::format("$upd{}", index);
  d.diverged = run.status == RunStatus::kDiverged;
  d.regulated = run.status == RunStatus::kRegulated;
  d.cut = points;
  d.all = DataRanges(n, m);
  for (std::size_t k = 0; k < points; ++k) {
    d.t.Add(run.t[k]);
    AddPoint(run, k, d.cost[k], &d.all);
  }
  d.view = d.all;
  return d;
}

/// The magnitude of each state against which a run that leaves is cut: the largest |x_i| of the
/// regulated runs and of every run's start (0: the state decides no cut). Per state, in its own
/// unit: a norm of x would add millimetres to amperes.
std::vector<double> StateScales(const std::vector<RunData>& runs, int n) {
  std::vector<double> scale(static_cast<std::size_t>(n), 0.0);
  for (const RunData& d : runs) {
    if (d.run->x.empty()) continue;
    for (int i = 0; i < n; ++i) {
      double& s = scale[static_cast<std::size_t>(i)];
      const double x0 = std::abs(d.run->x.front()(i));
      if (std::isfinite(x0)) s = std::max(s, x0);
      const Range& r = d.all.state[static_cast<std::size_t>(i)];
      if (d.regulated && !r.empty()) s = std::max(s, std::max(std::abs(r.lo), std::abs(r.hi)));
    }
  }
  return scale;
}

/// Whether a run that is not regulated ends off the plot: its last state beyond kViewRatio times
/// a state's scale, or not finite (a ball that has fallen metres below a magnet whose set point
/// is millimetres away: not_regulated by the simulator's bound, which is in ||x0||, but leaving).
/// A bounded wandering (a limit cycle, a forced oscillation) ends inside and is not cut.
bool EndsOffThePlot(const Run& run, const std::vector<double>& scale) {
  if (run.x.empty()) return false;
  const Eigen::VectorXd& last = run.x.back();
  if (!last.allFinite()) return true;
  for (Eigen::Index i = 0; i < last.size(); ++i) {
    const double s = scale[static_cast<std::size_t>(i)];
    if (s > 0.0 && std::abs(last(i)) > kViewRatio * s) return true;
  }
  return false;
}

/// Cuts each run that leaves the plot (diverged, or not regulated and ending off it:
/// EndsOffThePlot()) where it leaves: from the first row where a state exceeds kViewRatio times
/// its scale (StateScales()) or is not finite, its rows no longer set y ranges (they are still
/// drawn, off the panel, to the run's end). Regulated runs are never cut: whatever their
/// transient, all of it is in range.
void CutDiverged(const Model& model, std::vector<RunData>* runs) {
  const std::vector<double> scale = StateScales(*runs, model.num_states);
  for (RunData& d : *runs) {
    if (d.regulated || !(d.diverged || EndsOffThePlot(*d.run, scale))) continue;
    const Run& run = *d.run;
    std::size_t k = 0;
    for (; k < run.t.size(); ++k) {
      if (!run.x[k].allFinite()) break;
      for (int i = 0; i < model.num_states; ++i) {
        const double s = scale[static_cast<std::size_t>(i)];
        if (s > 0.0 && std::abs(run.x[k](i)) > kViewRatio * s) {
          d.cut_state = i;
          d.cut_bound = kViewRatio * s;
          break;
        }
      }
      if (d.cut_state >= 0) break;
    }
    d.cut = k;
    d.view = DataRanges(model.num_states, model.num_inputs);
    for (std::size_t j = 0; j < k; ++j) AddPoint(run, j, d.cost[j], &d.view);
  }
}

/// The columns of a run's data blocks: t, x1..xn, u1..um, the gain entries row by row, the
/// accumulated cost, ||x|| (NaN unless positive: the log axis leaves it out).
int StateColumn(int i) { return 2 + i; }
int InputColumn(const Model& model, int i) { return 2 + model.num_states + i; }
int GainColumn(const Model& model, int i, int j) {
  return 2 + model.num_states + model.num_inputs + i * model.num_states + j;
}
int CostColumn(const Model& model) { return 2 + model.num_states + model.num_inputs * (1 + model.num_states); }
int NormColumn(const Model& model) { return CostColumn(model) + 1; }

void AppendRow(const Model& model, const RunData& d, std::size_t k, std::string* out) {
  const Run& run = *d.run;
  const int n = model.num_states, m = model.num_inputs;
  AppendValue(out, run.t[k]);
  for (int i = 0; i < n; ++i) AppendValue(out, run.x[k](i), ' ');
  for (int i = 0; i < m; ++i) AppendValue(out, run.u[k](i), ' ');
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j) AppendValue(out, run.K.empty() ? kNaN : run.K[k](i, j), ' ');
  AppendValue(out, d.cost[k], ' ');
  AppendValue(out, DrawnNorm(run.x[k]), ' ');
  *out += '\n';
}

/// The column names, as the data blocks' first comment line.
std::string ColumnHeader(const Model& model) {
  std::string out = "# t";
  for (const auto& s : model.StateNames()) out += ' ' + s;
  for (const auto& s : model.InputNames()) out += ' ' + s;
  // A name is the caller's text: a line break in it would end the comment inside the data block.
  for (char& c : out)
    if (static_cast<unsigned char>(c) < 0x20) c = ' ';
  for (int i = 0; i < model.num_inputs; ++i)
    for (int j = 0; j < model.num_states; ++j) out += fmt::format(" K{}_{}", i + 1, j + 1);
  return out + " cost norm\n";
}

/// The data blocks of a run: every drawn row, the rows with markers, the update instants.
std::string DataBlocks(const Model& model, const RunData& d, std::size_t index, std::size_t count) {
  const Run& run = *d.run;
  std::string out = d.block + " << EOD\n" + ColumnHeader(model);
  if (d.rows.size() < run.t.size())
    out += fmt::format("# {} of {} rows: per bucket of consecutive rows the first and each state's extremes\n",
                       d.rows.size(), run.t.size());
  for (const std::size_t k : d.rows) AppendRow(model, d, k, &out);
  out += "EOD\n" + d.marks + " << EOD\n" + ColumnHeader(model);
  for (const std::size_t k : MarkRows(run, d.rows, index, count)) AppendRow(model, d, k, &out);
  out += "EOD\n";
  if (d.updates.empty()) return out;
  out += d.updates + " << EOD\n# t of the gain updates\n";
  for (const double t : d.update_marks) {
    AppendValue(&out, t);
    out += '\n';
  }
  return out + "EOD\n";
}

std::string GainName(const Model& model, int i, int j) {
  return model.num_inputs == 1 ? fmt::format("K{}", j + 1) : fmt::format("K{}_{}", i + 1, j + 1);
}

std::string Status(const RunData& d) {
  const Run& r = *d.run;
  std::string s(NameOf(r.status));
  if (r.status == RunStatus::kRegulated || r.status == RunStatus::kNotRegulated) {
    if (std::isfinite(r.cost_trapz)) s += fmt::format(", cost {:.5g}", r.cost_trapz);
  } else {
    s += fmt::format(" at t = {:.4g}", r.t_end);
  }
  return s;
}

/// How a curve is drawn: colour, dash type and point marker, each cycled, so that any two of
/// the first 35 styles differ in at least two of them.
struct Style {
  const char* color;
  int dash;
  int point;
};
/// Filled circle, square, triangle, diamond, inverted triangle, then open circle and square.
constexpr std::array<int, 7> kPoints = {7, 5, 9, 13, 11, 6, 4};
Style StyleOf(std::size_t i) { return {Color(i), DashType(i), kPoints[i % kPoints.size()]}; }

/// One curve: its line from `block`, its markers from `marks`, and a legend entry showing both.
struct Curve {
  std::string block, marks;
  std::string columns;  ///< gnuplot's "using", e.g. "1:3"
  Style style;
  double width = 2.0;
  std::string title;
};

std::string Join(const std::vector<std::string>& parts, const std::string& separator) {
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i) out += (i ? separator : "") + parts[i];
  return out;
}

/// A plot command: all lines, then all markers on top, then `items` (more drawing, notitle),
/// then the legend: one keyentry per curve (so that an entry shows the line and its marker
/// together) and `keys`.
std::string PlotCommand(const std::vector<Curve>& curves, const std::vector<std::string>& items = {},
                        const std::vector<std::string>& keys = {}) {
  std::vector<std::string> parts;
  for (const Curve& c : curves)
    parts.push_back(fmt::format("{} using {} with lines lw {:.3g} lc rgb '{}' dt {} notitle", c.block, c.columns,
                                c.width, c.style.color, c.style.dash));
  for (const Curve& c : curves)
    if (!c.marks.empty())
      parts.push_back(fmt::format("{} using {} with points pt {} ps 1.6 lw 1.5 lc rgb '{}' notitle", c.marks,
                                  c.columns, c.style.point, c.style.color));
  parts.insert(parts.end(), items.begin(), items.end());
  for (const Curve& c : curves)
    parts.push_back(fmt::format("keyentry with linespoints lw {:.3g} lc rgb '{}' dt {} pt {} ps 1.6 title {}",
                                c.width, c.style.color, c.style.dash, c.style.point, Quoted(c.title)));
  parts.insert(parts.end(), keys.begin(), keys.end());
  // gnuplot sizes a legend column by the longest entry at an average character width that
  // proportional fonts undercut by about a quarter: without this a row of three controllers
  // wraps, with a fixed cut short entries overlap.
  std::size_t longest = 0;
  for (const std::string& part : parts) {
    const std::size_t title = part.rfind(" title \"");
    if (title == std::string::npos) continue;
    std::size_t chars = 0;  // UTF-8 code points
    for (std::size_t i = title + 8; i + 1 < part.size(); ++i)
      chars += (static_cast<unsigned char>(part[i]) & 0xC0) != 0x80;
    longest = std::max(longest, chars);
  }
  return fmt::format("set key width {}\n", -static_cast<int>(longest / 4)) + "plot " +
         Join(parts, ", \\\n     ") + "\n";
}

/// Settings shared by every panel: the legend in a row above the panel, where it cannot cover
/// data and leaves the panel the full width; labels are the user's text (noenhanced: "x_1" is
/// not a subscript). Fixed side margins (in characters) make stacked panels share their x axis.
std::string PanelSetup(const std::string& xrange) {
  return "set grid lw 1 lc rgb '#cccccc'\n"
         "set key outside top center horizontal Left reverse samplen 3\n"
         "set lmargin 11\n"
         "set rmargin 3\n"
         "set xrange " + xrange + "\n";
}

/// The time axis is labelled under the bottom panel of a stack only.
std::string TimeLabel(bool bottom) { return bottom ? "set xlabel \"time t [s]\" noenhanced\n" : "unset xlabel\n"; }

std::string YLabel(const std::string& text) { return "set ylabel " + Quoted(text) + " noenhanced\n"; }

/// "set multiplot" with the figure's title unless titles are off.
std::string Multiplot(std::size_t panels, const std::string& title, const PlotOptions& options) {
  std::string s = fmt::format("set multiplot layout {},1", panels);
  if (options.title) s += " title " + Quoted(title);
  return s + "\n";
}

/// Line widths of overlaid runs: earlier runs wider, so a run that coincides with a later one
/// (SDRE and IRL-SDRE on the paper's example) still shows as a rim around it.
double OverlayWidth(std::size_t run, std::size_t runs) {
  return 2.0 + 1.5 * static_cast<double>(std::min<std::size_t>(runs - 1 - run, 3));
}

/// Where the y axes of a diverged run are cut, for its title.
std::string CutNote(const Model& model, const RunData& d) {
  if (!d.cut_short()) return {};
  const double t = d.run->t[d.cut];
  if (d.cut_state < 0) return fmt::format("(axes cut from t = {:.4g}; the state becomes non-finite)", t);
  return fmt::format("(axes cut from t = {:.4g}, where {} passes {:.3g})", t,
                     model.StateLabels()[static_cast<std::size_t>(d.cut_state)], d.cut_bound);
}

std::string LimitText(double v) { return FormatNumber(v, number_format::kShort); }

/// A panel's y label for the signals `group` (of one unit) among `labels`: the signal's own label
/// when it is alone, else `what` and the unit.
std::string GroupLabel(const std::vector<std::string>& labels, const std::vector<int>& group, const std::string& what) {
  if (group.size() == 1) return labels[static_cast<std::size_t>(group.front())];
  const std::string unit = detail::LabelUnit(labels[static_cast<std::size_t>(group.front())]);
  return unit.empty() ? what : what + " [" + unit + "]";
}

/// Ticks at the gain update instants (sampled and triggered runs) along the bottom of a panel
/// whose y axis is `y`, and their legend entry.
void UpdateTicks(const RunData& d, std::pair<double, double> y, std::vector<std::string>* items,
                 std::vector<std::string>* keys) {
  if (d.updates.empty()) return;
  items->push_back(fmt::format("{} using 1:({}):(0):({}) with vectors nohead lw 1.5 lc rgb '#444444' notitle",
                               d.updates, PlotNumber(y.first), PlotNumber(0.06 * (y.second - y.first))));
  keys->push_back(fmt::format("keyentry with impulses lw 1.5 lc rgb '#444444' title {}",
                              Quoted(fmt::format("gain updates ({})", d.run->update_times.size()))));
}

/// A panel of a run's own figure: the states of one unit.
std::string StatePanel(const Model& model, const RunData& d, const std::vector<int>& group) {
  const std::vector<std::string> labels = model.StateLabels();
  std::vector<Curve> curves;
  Range y;
  for (const int i : group) {
    curves.push_back({d.block, d.marks, fmt::format("1:{}", StateColumn(i)), StyleOf(static_cast<std::size_t>(i)), 2.0,
                      labels[static_cast<std::size_t>(i)]});
    y.Add(d.view.state[static_cast<std::size_t>(i)]);
  }
  return YLabel(GroupLabel(labels, group, "state")) + "set yrange " + y.Padded() + "\n" + PlotCommand(curves);
}

/// The gains: all of K for one input (K1..Kn), else the row of input `row` (K_row1..K_rown), in
/// its own panel: the rows have their inputs' units, and m n curves on one axis cannot be read.
/// K_ij multiplies x_j: it has x_j's colour and dash.
std::string GainPanel(const Model& model, const RunData& d, int row) {
  std::vector<Curve> curves;
  for (int j = 0; j < model.num_states; ++j)
    curves.push_back({d.block, d.marks, fmt::format("1:{}", GainColumn(model, row, j)),
                      StyleOf(static_cast<std::size_t>(j)), 2.0, GainName(model, row, j)});
  const Range& y = d.view.gain[static_cast<std::size_t>(row)];
  const std::string label = model.num_inputs == 1
                                ? std::string("gain K")
                                : fmt::format("gain K, row {} ({})", row + 1,
                                              model.InputLabels()[static_cast<std::size_t>(row)]);
  std::string s = YLabel(label) + "set yrange " + y.Padded() + "\n";
  if (y.empty()) s += "set label 1 \"no finite gains\" at graph 0.5, graph 0.5 center\n";
  std::vector<std::string> items, keys;
  UpdateTicks(d, y.Bounds(), &items, &keys);
  return s + PlotCommand(curves, items, keys) + "unset label 1\n";
}

/// The panel of the inputs `group` (of one unit) applied to the plant, with the model's finite
/// actuator limits as thin dashed lines in the input's colour. A limit within one data span of
/// the inputs extends the y range (so a saturating run shows its limit, a far one does not
/// flatten u); a limit outside the final range is not drawn, so no line lands outside its panel,
/// and the legend gives every limit's value either way.
std::string InputPanel(const Model& model, const RunData& d, const std::vector<int>& group) {
  const int m = model.num_inputs;
  const std::vector<std::string> labels = model.InputLabels();
  Range data;
  for (const int i : group) data.Add(d.view.input[static_cast<std::size_t>(i)]);
  Range y = data;
  const double span = data.empty() ? 0.0 : std::max(data.hi - data.lo, std::max(std::abs(data.lo), std::abs(data.hi)));
  const auto limit = [](const Eigen::VectorXd& v, int i, double none) { return v.size() ? v(i) : none; };
  for (const int i : group)
    for (const double v : {limit(model.u_min, i, -kInf), limit(model.u_max, i, kInf)})
      if (std::isfinite(v) && !data.empty() && v >= data.lo - span && v <= data.hi + span) y.Add(v);
  const auto bounds = y.Bounds();
  std::string s = YLabel(GroupLabel(labels, group, "input u")) + "set yrange " + y.Padded() + "\n";
  std::vector<std::string> items, keys;
  for (const int i : group) {
    const double lo = limit(model.u_min, i, -kInf), hi = limit(model.u_max, i, kInf);
    if (!std::isfinite(lo) && !std::isfinite(hi)) continue;
    const Style style = StyleOf(static_cast<std::size_t>(i));
    std::vector<std::string> off;
    for (const double v : {lo, hi}) {
      if (!std::isfinite(v)) continue;
      if (v >= bounds.first && v <= bounds.second) {
        s += fmt::format("set arrow from graph 0, first {0} to graph 1, first {0} nohead lw 1 dt 2 lc rgb '{1}' front\n",
                         PlotNumber(v), style.color);
      } else {
        off.push_back(LimitText(v));
      }
    }
    keys.push_back(fmt::format("keyentry with lines lw 1 dt 2 lc rgb '{}' title {}", style.color,
                               Quoted((m == 1 ? std::string("limits") : labels[static_cast<std::size_t>(i)] + " limits") +
                                      " [" + LimitText(lo) + ", " + LimitText(hi) + "]" +
                                      (off.empty() ? "" : " (" + Join(off, ", ") + " off the axis)"))));
  }
  UpdateTicks(d, bounds, &items, &keys);
  std::vector<Curve> curves;
  for (const int i : group)
    curves.push_back({d.block, d.marks, fmt::format("1:{}", InputColumn(model, i)), StyleOf(static_cast<std::size_t>(i)),
                      2.0, labels[static_cast<std::size_t>(i)]});
  return s + PlotCommand(curves, items, keys) + "unset arrow\n";
}

/// The stacked panels of one run: the states (a panel per unit), the gains (a panel per input
/// when m > 1), the inputs (a panel per unit).
std::string RunFigure(const Model& model, const RunData& d, const PlotOptions& options) {
  const auto states = detail::UnitGroups(model.StateLabels()), inputs = detail::UnitGroups(model.InputLabels());
  std::string title = d.run->controller + ": " + Status(d);
  if (d.cut_short()) title += "\n" + CutNote(model, d);
  std::string s = Multiplot(detail::RunFigurePanels(model), title, options) + PanelSetup(d.t.Exact()) + TimeLabel(false);
  for (const auto& group : states) s += StatePanel(model, d, group);
  for (int row = 0; row < model.num_inputs; ++row) s += GainPanel(model, d, row);
  for (std::size_t g = 0; g < inputs.size(); ++g) s += TimeLabel(g + 1 == inputs.size()) + InputPanel(model, d, inputs[g]);
  return s + "unset multiplot\n";
}

/// Y range of an overlay: every run's, a diverged run's up to its cut.
template <typename Select>
Range OverlayRange(const std::vector<RunData>& runs, Select select) {
  Range r;
  for (const RunData& d : runs) r.Add(select(d.view));
  return r;
}

/// Dotted vertical lines where diverged runs end, and a note for the title on them and on the runs
/// that leave the plot without diverging.
std::string DivergedMarks(const std::vector<RunData>& runs, std::string* note) {
  std::string s;
  std::vector<std::string> notes;
  for (std::size_t r = 0; r < runs.size(); ++r) {
    if (!runs[r].diverged && runs[r].cut_short())  // not regulated, and ending off the plot
      notes.push_back(fmt::format("{} leaves the plot at t = {:.4g}", runs[r].run->controller,
                                  runs[r].run->t[runs[r].cut]));
    if (!runs[r].diverged || runs[r].t.empty()) continue;
    s += fmt::format("set arrow from {0}, graph 0 to {0}, graph 1 nohead lw 1.5 dt 3 lc rgb '{1}'\n",
                     PlotNumber(runs[r].t.hi), Color(r));
    notes.push_back(fmt::format("{} diverged at t = {:.4g} (dotted line)", runs[r].run->controller, runs[r].t.hi));
  }
  if (!notes.empty()) *note = "\n" + Join(notes, ", ");
  return s;
}

std::string Xrange(const std::vector<RunData>& runs) {
  Range t;
  for (const RunData& d : runs) t.Add(d.t);
  return t.Exact();
}

/// Run r's curve of the given columns in an overlay: the run's style, wherever it is drawn.
Curve OverlayCurve(const std::vector<RunData>& runs, std::size_t r, const std::string& columns) {
  return {runs[r].block, runs[r].marks, columns, StyleOf(r), OverlayWidth(r, runs.size()), runs[r].run->controller};
}

/// ||x|| on a log axis: at most kNormDecades below its largest drawn value (below that the
/// numbers are rounding of a state that has converged).
constexpr double kNormDecades = 15.0;

/// The ||x|| panel of the states' overlay (drawn only when the states share a unit).
std::string NormPanel(const Model& model, const std::vector<RunData>& runs) {
  // The top is cut as the other overlays' are; the bottom, where runs converge, is every run's.
  Range y = OverlayRange(runs, [](const DataRanges& r) { return r.norms; });
  std::string s = TimeLabel(true) + YLabel("||x|| (log scale)") + "set logscale y\nset format y \"1e%T\"\n";
  if (y.empty()) {
    s += "set yrange [0.1:10]\nset label 1 \"no positive finite ||x||\" at graph 0.5, graph 0.5 center\n";
  } else {
    double least = y.lo;
    for (const RunData& d : runs) least = std::min(least, d.all.norms.lo);
    const double lo = std::max(least, y.hi * std::pow(10.0, -kNormDecades));
    s += "set yrange " + RangeText(lo / 2.0, y.hi * 2.0) + "\n";
  }
  std::vector<Curve> curves;
  for (std::size_t r = 0; r < runs.size(); ++r) curves.push_back(OverlayCurve(runs, r, fmt::format("1:{}", NormColumn(model))));
  return s + PlotCommand(curves);
}

/// One panel per state, each with the state of every run and its own range, and a last one with
/// ||x(t)|| unless the labels give the states different units (a norm across units is not a size).
std::string StatesFigure(const Model& model, const std::vector<RunData>& runs, const PlotOptions& options) {
  const std::vector<std::string> labels = model.StateLabels();
  const int n = model.num_states;
  const bool norm = detail::UnitGroups(labels).size() == 1;
  std::string note;
  const std::string marks = DivergedMarks(runs, &note);
  std::string s = Multiplot(detail::StatesFigurePanels(model), "states" + note, options) + PanelSetup(Xrange(runs)) +
                  marks + TimeLabel(false);
  for (int i = 0; i < n; ++i) {
    const Range y = OverlayRange(runs, [i](const DataRanges& r) { return r.state[static_cast<std::size_t>(i)]; });
    if (!norm && i + 1 == n) s += TimeLabel(true);
    s += YLabel(labels[static_cast<std::size_t>(i)]) + "set yrange " + y.Padded() + "\n";
    std::vector<Curve> curves;
    for (std::size_t r = 0; r < runs.size(); ++r) curves.push_back(OverlayCurve(runs, r, fmt::format("1:{}", StateColumn(i))));
    s += PlotCommand(curves);
  }
  if (norm) s += NormPanel(model, runs);
  return s + "unset multiplot\n";
}

std::string CostFigure(const Model& model, const std::vector<RunData>& runs, const PlotOptions& options) {
  std::string note;
  const std::string marks = DivergedMarks(runs, &note);
  std::string s = Multiplot(1, "accumulated running cost x'Q(x)x + u'R(x)u" + note, options);
  s += PanelSetup(Xrange(runs)) + marks + TimeLabel(true);
  Range y = OverlayRange(runs, [](const DataRanges& r) { return r.costs; });
  y.Add(0.0);
  s += YLabel("accumulated cost") + "set yrange " + y.Padded() + "\n";
  std::vector<Curve> curves;
  for (std::size_t r = 0; r < runs.size(); ++r) curves.push_back(OverlayCurve(runs, r, fmt::format("1:{}", CostColumn(model))));
  return s + PlotCommand(curves) + "unset multiplot\n";
}

/// x2 against x1 (two states only), every run in its overlay style, the start of each marked by
/// a black ring. The ranges are cut as the overlays' are.
std::string PhaseFigure(const Model& model, const std::vector<RunData>& runs, const PlotOptions& options) {
  const std::vector<std::string> labels = model.StateLabels();
  std::vector<std::string> notes;
  for (const RunData& d : runs)
    if (d.cut_short()) notes.push_back(d.run->controller + (d.diverged ? " diverges and leaves the plot" : " leaves the plot"));
  std::string s = Multiplot(1, "phase portrait" + (notes.empty() ? std::string() : "\n" + Join(notes, ", ")), options);
  const Range x = OverlayRange(runs, [](const DataRanges& r) { return r.state[0]; });
  const Range y = OverlayRange(runs, [](const DataRanges& r) { return r.state[1]; });
  s += "set grid lw 1 lc rgb '#cccccc'\n"
       "set key outside top center horizontal Left reverse samplen 3\n"
       "set lmargin 11\nset rmargin 3\n";
  s += "set xlabel " + Quoted(labels[0]) + " noenhanced\n" + YLabel(labels[1]);
  s += "set xrange " + x.Padded() + "\nset yrange " + y.Padded() + "\n";
  std::vector<Curve> curves;
  std::vector<std::string> starts;
  for (std::size_t r = 0; r < runs.size(); ++r) {
    curves.push_back(OverlayCurve(runs, r, fmt::format("{}:{}", StateColumn(0), StateColumn(1))));
    starts.push_back(fmt::format("{} every ::0::0 using {}:{} with points pt 6 ps 3 lw 2 lc rgb 'black' notitle",
                                 runs[r].block, StateColumn(0), StateColumn(1)));
  }
  return s + PlotCommand(curves, starts, {"keyentry with points pt 6 ps 3 lw 2 lc rgb 'black' title \"start\""}) +
         "unset multiplot\n";
}

/// The PDF is the PNG at 192 pixels per inch (a 2x screen's): the default 1200 px width is
/// 6.25 in, within the text width of a letter or A4 page, so it goes into a document unscaled.
/// pngcairo renders a point as 4/3 pixel and a line width of 1 as 1 pixel, pdfcairo a line width
/// of 1 as 0.5 pt: the PDF's fonts are half the PNG's points and its lines 3/4 of its widths.
constexpr double kPdfPixelsPerInch = 192.0;

std::string Terminal(const std::string& extension, int width, int height, double scale) {
  const int font = static_cast<int>(std::lround(14.0 * scale));
  if (extension == "png")
    return fmt::format(
        "if (strstrt(GPVAL_TERMINALS, \" pngcairo \") > 0) {{\n"
        "  set terminal pngcairo size {0},{1} noenhanced font \"sans,{2}\" linewidth {3:.3g} background rgb 'white'\n"
        "}} else {{\n"
        "  set terminal png size {0},{1} noenhanced linewidth {3:.3g} background rgb 'white'\n"
        "}}\n",
        width, height, font, scale);
  if (extension == "pdf")
    return fmt::format(
        "set terminal pdfcairo size {:.4g}in,{:.4g}in noenhanced font \"sans,{:.3g}\" linewidth {:.3g} "
        "background rgb 'white'\n",
        width / kPdfPixelsPerInch, height / kPdfPixelsPerInch, font * 96.0 / kPdfPixelsPerInch,
        scale * 144.0 / kPdfPixelsPerInch);
  return fmt::format(
      "set terminal svg size {},{} fixed noenhanced font \"sans,{}\" linewidth {:.3g} background rgb 'white'\n",
      width, height, font, scale);
}

/// The script of a figure, for gnuplot to read: a scratch file (removed after the run), so a
/// plain write; the figures themselves are put in place atomically.
void WriteScript(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) throw WriteError("cannot write " + path.string() + ": " + std::strerror(errno));
}

void RemoveQuietly(const fs::path& path) {
  std::error_code ec;
  fs::remove(path, ec);
}

/// Why a gnuplot run drew no figure, for the warning; empty when it did.
std::string Failure(const detail::ProgramResult& run, const std::string& stem, const PlotOptions& options) {
  using End = detail::ProgramResult::End;
  if (run.ok()) return {};
  if (run.end == End::kTimedOut)
    return fmt::format("figure {} not drawn: gnuplot did not finish within the time limit of {} s and was stopped",
                       stem, FormatNumber(options.time_limit_s, number_format::kShort));
  std::string why = run.output;
  std::replace(why.begin(), why.end(), '\n', ' ');
  if (why.size() > 300) why = why.substr(0, 300) + "...";
  return fmt::format("figure {} not drawn: gnuplot failed (exit code {}): {}", stem, run.exit_code, why);
}

/// Draws one figure in every format: one gnuplot run on a script in dir, outputs under temporary
/// names, put in place when gnuplot succeeded. Returns why it failed, or nothing.
std::string Draw(const fs::path& dir, const detail::GnuplotFigure& figure, const std::vector<std::string>& extensions,
                 const PlotOptions& options, std::vector<fs::path>* files) {
  const int height = std::max(100, figure.height_px);
  const double scale = options.width_px / 700.0;
  std::vector<std::pair<fs::path, fs::path>> outputs;  // (temporary, final)
  std::string script = "# drawn by sdre::WriteFigures\nreset session\n" + figure.data;
  for (const std::string& extension : extensions) {
    const fs::path final_path = dir / (figure.stem + "." + extension);
    const fs::path tmp = final_path.string() + ".tmp";
    outputs.emplace_back(tmp, final_path);
    script += "reset\n" + Terminal(extension, options.width_px, height, scale);
    script += "set output " + PathLiteral(tmp) + "\n" + figure.body + "set output\n";
  }
  const fs::path script_path = dir / (figure.stem + ".gp.tmp");
  WriteScript(script_path, script);
  const detail::ProgramResult run = RunGnuplot(options, {script_path.string()});
  RemoveQuietly(script_path);
  if (std::string why = Failure(run, figure.stem, options); !why.empty()) {
    for (const auto& [tmp, final_path] : outputs) RemoveQuietly(tmp);
    return why;
  }
  for (const auto& [tmp, final_path] : outputs) {
    std::error_code ec;
    if (!fs::is_regular_file(tmp, ec) || fs::file_size(tmp, ec) == 0)
      throw WriteError("gnuplot wrote no figure to " + tmp.string());
    ReplaceFileAtomically(tmp, final_path);
    files->push_back(final_path);
  }
  return {};
}

/// Whether `gnuplot` has the terminal `name` (its GPVAL_TERMINALS, a list of words); false when
/// gnuplot cannot say.
bool HasTerminal(const PlotOptions& options, const std::string& name) {
  const detail::ProgramResult terminals = RunGnuplot(options, {"-e", "print GPVAL_TERMINALS"});
  if (!terminals.ok()) return false;
  std::string word;
  for (const char c : terminals.output + " ") {
    if (std::isspace(static_cast<unsigned char>(c))) {
      if (word == name) return true;
      word.clear();
    } else {
      word += c;
    }
  }
  return false;
}

/// File stems: the controller names, with "_2", "_3", ... for repeats and the overlays' names.
std::vector<std::string> Stems(const std::vector<Run>& runs) {
  std::set<std::string> used = {"states", "cost", "phase"};
  std::vector<std::string> stems;
  for (const Run& r : runs) {
    const bool safe = !r.controller.empty() && r.controller != "." && r.controller != ".." &&
                      r.controller.find_first_of("/\\") == std::string::npos;
    if (!safe) throw std::invalid_argument("WriteFigures: the controller name '" + r.controller +
                                           "' cannot name a file");
    std::string stem = r.controller;
    for (int k = 2; used.count(stem) > 0; ++k) stem = fmt::format("{}_{}", r.controller, k);
    used.insert(stem);
    stems.push_back(stem);
  }
  return stems;
}

}  // namespace

namespace detail {

std::string LabelUnit(const std::string& label) {
  const std::size_t end = label.find_last_not_of(' ');
  if (end == std::string::npos || label[end] != ']') return {};
  const std::size_t open = label.rfind('[', end);
  if (open == std::string::npos) return {};
  std::string unit = label.substr(open + 1, end - open - 1);
  const std::size_t first = unit.find_first_not_of(' '), last = unit.find_last_not_of(' ');
  return first == std::string::npos ? std::string() : unit.substr(first, last - first + 1);
}

std::vector<std::vector<int>> UnitGroups(const std::vector<std::string>& labels) {
  std::vector<std::vector<int>> groups;
  std::vector<std::string> units;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const std::string unit = LabelUnit(labels[i]);
    const auto at = std::find(units.begin(), units.end(), unit);
    if (at == units.end()) {
      units.push_back(unit);
      groups.push_back({static_cast<int>(i)});
    } else {
      groups[static_cast<std::size_t>(at - units.begin())].push_back(static_cast<int>(i));
    }
  }
  return groups;
}

std::size_t RunFigurePanels(const Model& model) {
  return UnitGroups(model.StateLabels()).size() + static_cast<std::size_t>(model.num_inputs) +
         UnitGroups(model.InputLabels()).size();
}

std::size_t StatesFigurePanels(const Model& model) {
  return static_cast<std::size_t>(model.num_states) + (UnitGroups(model.StateLabels()).size() == 1 ? 1 : 0);
}

std::vector<double> UpdateMarks(const Run& run) {
  if (run.control.mode == ControlMode::kContinuous || run.update_times.empty()) return {};
  const std::size_t count = run.update_times.size();
  if (count <= kMaxUpdateMarks) return run.update_times;
  // One mark per bucket of the time span, the bucket's first update: a figure is about 1000
  // pixels wide, so denser ticks would only merge.
  const double t0 = run.update_times.front(), span = run.update_times.back() - t0;
  std::vector<double> marks;
  long last = -1;
  for (const double t : run.update_times) {
    const long bucket = span > 0.0 ? static_cast<long>((t - t0) / span * static_cast<double>(kMaxUpdateMarks - 1)) : 0;
    if (bucket != last) marks.push_back(t);
    last = bucket;
  }
  return marks;
}

PlotResult DrawGnuplotFigures(const fs::path& dir, const std::vector<GnuplotFigure>& figures,
                              const PlotOptions& options) {
  if (options.width_px < 100 || options.height_px < 100)
    throw std::invalid_argument(fmt::format("figures: the size {}x{} is below 100 pixels", options.width_px,
                                            options.height_px));
  if (!(options.time_limit_s > 0.0) || !std::isfinite(options.time_limit_s))
    throw std::invalid_argument("figures: the gnuplot time limit " + FormatNumber(options.time_limit_s, number_format::kShort) +
                                " s is not a finite number > 0");
  PlotResult result;
  if (!options.png && !options.svg && !options.pdf) {
    result.warning = "no figure format selected (options.png, svg and pdf are false): figures skipped";
    return result;
  }
  const detail::ProgramResult version = RunGnuplot(options, {"--version"});
  if (!version.ok() || version.output.find("gnuplot") == std::string::npos) {
    result.warning = fmt::format("gnuplot not found ('{} --version' failed): figures skipped; the data are in {}",
                                 options.gnuplot, dir.string());
    return result;
  }
  std::vector<std::string> extensions;
  if (options.png) extensions.push_back("png");
  if (options.svg) extensions.push_back("svg");
  std::string skipped;  // a format gnuplot cannot write: said, not a failure
  if (options.pdf) {
    if (HasTerminal(options, "pdfcairo")) {
      extensions.push_back("pdf");
    } else {
      skipped = "gnuplot lists no pdfcairo terminal: PDF figures skipped";
    }
  }
  if (extensions.empty()) {
    result.warning = skipped;
    return result;
  }
  for (const GnuplotFigure& g : figures)
    if (g.stem.empty() || g.stem.find_first_of("/\\") != std::string::npos || g.stem == "." || g.stem == "..")
      throw std::invalid_argument("figures: '" + g.stem + "' cannot name a file");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw WriteError("cannot create the output directory " + dir.string() + ": " + ec.message());
  // One gnuplot per figure, as many at once as there are cores (a sweep draws two per
  // controller); the files and warnings are collected in the figures' order.
  std::vector<std::string> why(figures.size());
  std::vector<std::vector<fs::path>> files(figures.size());
  detail::ParallelFor(figures.size(), detail::WorkerCount(0, figures.size()),
                      [&](std::size_t k) { why[k] = Draw(dir, figures[k], extensions, options, &files[k]); });
  std::vector<std::string> failed;
  for (std::size_t k = 0; k < figures.size(); ++k) {
    result.files.insert(result.files.end(), files[k].begin(), files[k].end());
    if (!why[k].empty()) failed.push_back(std::move(why[k]));
  }
  result.drawn = failed.empty();
  std::vector<std::string> warnings;
  if (!failed.empty())
    warnings.push_back(failed.front() +
                       (failed.size() > 1 ? fmt::format(" (and {} more figures)", failed.size() - 1) : ""));
  if (!skipped.empty()) warnings.push_back(skipped);
  result.warning = Join(warnings, "; ");
  return result;
}

std::string GnuplotString(const std::string& text) { return Quoted(text); }

std::vector<GnuplotFigure> RunFigures(const Model& model, const std::vector<Run>& runs, const PlotOptions& options) {
  if (options.width_px < 100 || options.height_px < 100)
    throw std::invalid_argument(fmt::format("WriteFigures: options.width_px = {} and height_px = {} must be >= 100",
                                            options.width_px, options.height_px));
  model.Validate();
  const std::vector<std::string> stems = Stems(runs);
  std::vector<RunData> data;
  for (std::size_t r = 0; r < runs.size(); ++r) {
    data.push_back(Prepare(model, runs[r], r));
    data.back().stem = stems[r];
  }
  CutDiverged(model, &data);
  // One panel needs room for a title and a legend too: 3/5 rather than 1/2 of two panels.
  const auto height = [&](std::size_t panels) {
    return panels == 1 ? options.height_px * 3 / 5 : static_cast<int>(panels) * options.height_px / 2;
  };
  std::vector<GnuplotFigure> figures;
  std::string all_blocks;
  for (std::size_t r = 0; r < data.size(); ++r) {
    const std::string blocks = DataBlocks(model, data[r], r, data.size());
    all_blocks += blocks;
    figures.push_back({data[r].stem, height(RunFigurePanels(model)), blocks, RunFigure(model, data[r], options)});
  }
  if (!data.empty()) {
    figures.push_back({"states", height(StatesFigurePanels(model)), all_blocks, StatesFigure(model, data, options)});
    figures.push_back({"cost", height(1), all_blocks, CostFigure(model, data, options)});
    if (model.num_states == 2) figures.push_back({"phase", options.width_px, all_blocks, PhaseFigure(model, data, options)});
  }
  return figures;
}

}  // namespace detail

std::vector<double> AccumulatedCost(const Model& model, const Run& run) {
  const std::size_t points = run.t.size();
  if (run.x.size() != points || run.u.size() != points)
    throw std::invalid_argument(fmt::format("AccumulatedCost: run '{}' has {} times but {} states and {} inputs",
                                            run.controller, points, run.x.size(), run.u.size()));
  std::vector<double> cost(points, kNaN);
  double previous_rate = kNaN;
  // A simulated run carries its running cost (Run::running, evaluated in the loop); only a run
  // built by hand without it is evaluated here.
  const bool kept = run.running.size() == points;
  std::optional<ModelEvaluator> evaluator;
  if (!kept) evaluator.emplace(model);
  for (std::size_t k = 0; k < points; ++k) {
    const auto x = run.x[k];
    const auto u = run.u[k];
    double rate = kNaN;
    if (x.size() != model.num_states)
      throw std::invalid_argument(fmt::format("AccumulatedCost: run '{}' point {}: x has {} entries, the model {}",
                                              run.controller, k, x.size(), model.num_states));
    if (kept) {
      if (x.allFinite() && u.allFinite()) rate = run.running[k];
    } else if (x.allFinite() && u.allFinite()) {
      const SdcMatrices& s = evaluator->Sdc(run.t[k], x);
      if (u.size() != s.R.rows())
        throw std::invalid_argument(fmt::format("AccumulatedCost: run '{}' point {}: u has {} entries, R(x) is {}x{}",
                                                run.controller, k, u.size(), s.R.rows(), s.R.cols()));
      rate = x.dot(s.Q * x) + u.dot(s.R * u);
    }
    if (k == 0) {
      cost[k] = std::isfinite(rate) ? 0.0 : kNaN;
    } else {
      cost[k] = cost[k - 1] + 0.5 * (run.t[k] - run.t[k - 1]) * (previous_rate + rate);
    }
    previous_rate = rate;
  }
  for (double& c : cost)
    if (!std::isfinite(c)) c = kNaN;
  return cost;
}

PlotResult WriteFigures(const fs::path& dir, const Model& model, const std::vector<Run>& runs,
                        const PlotOptions& options) {
  return detail::DrawGnuplotFigures(dir, detail::RunFigures(model, runs, options), options);
}

/// The rows a figure draws. A figure is about 1000 pixels wide, and gnuplot spends about 10 us
/// per point and line: 50,000 output points (an integrator at the evaluation budget) took 1.7 s
/// of gnuplot per run. Above 4 points per bucket of kPlotBuckets the rows are thinned to, per
/// bucket of consecutive rows, the first and the rows where each state (up to 16 of them) has its
/// least and largest value, so the drawn envelope of every state is the data's. The CSV keeps
/// every row.
std::vector<std::size_t> detail::PlotRows(const Run& run) {
  constexpr std::size_t kPlotBuckets = 1000;
  const std::size_t points = run.t.size();
  std::vector<std::size_t> rows;
  if (points <= 4 * kPlotBuckets) {
    rows.resize(points);
    for (std::size_t k = 0; k < points; ++k) rows[k] = k;
    return rows;
  }
  const Eigen::Index n = points == 0 ? 0 : std::min<Eigen::Index>(run.x[0].size(), 16);
  std::vector<std::size_t> keep;
  for (std::size_t b = 0; b < kPlotBuckets; ++b) {
    const std::size_t lo = b * points / kPlotBuckets, hi = (b + 1) * points / kPlotBuckets;
    if (lo >= hi) continue;
    keep.assign(1, lo);
    for (Eigen::Index i = 0; i < n; ++i) {
      std::size_t kmin = lo, kmax = lo;
      for (std::size_t k = lo; k < hi; ++k) {
        if (run.x[k](i) < run.x[kmin](i)) kmin = k;
        if (run.x[k](i) > run.x[kmax](i)) kmax = k;
      }
      keep.push_back(kmin);
      keep.push_back(kmax);
    }
    std::sort(keep.begin(), keep.end());
    keep.erase(std::unique(keep.begin(), keep.end()), keep.end());
    rows.insert(rows.end(), keep.begin(), keep.end());
  }
  if (rows.back() != points - 1) rows.push_back(points - 1);
  return rows;
}

}  // namespace sdre
