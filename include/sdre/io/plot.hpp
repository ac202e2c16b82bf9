#pragma once
/// @file
/// Figures of a set of runs drawn by gnuplot, like the paper's Figures 1 to 3 (Section V): per
/// controller the states x(t), the gains K(x(t)) and the inputs u(t), plus overlays of all
/// controllers (the states and ||x(t)||, the accumulated running cost, and for two states the
/// phase portrait). gnuplot is an optional run-time tool: without it no figures are drawn and the
/// result says so; the numbers themselves are in the report (report.hpp).

#include <sdre/model/model.hpp>
#include <sdre/sim/simulate.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace sdre {

/// Options of WriteFigures().
struct PlotOptions {
  /// Program to run (looked up on PATH unless it contains a '/'). It is started directly, never
  /// through a shell, so its name and the script's path reach it as they are.
  std::string gnuplot = "gnuplot";
  /// Wall-clock limit of each gnuplot run in seconds (one figure in all its formats, and the
  /// version and terminal checks): a figure still drawing then is stopped (its process group is
  /// killed) and left out with a warning naming it. Default 120 s: a figure of the most rows the
  /// figures draw takes a few seconds.
  double time_limit_s = 120.0;
  bool png = true;                  ///< write .png (terminal pngcairo, or png when cairo is missing)
  bool svg = true;                  ///< write .svg
  bool pdf = true;                  ///< write .pdf (terminal pdfcairo; skipped when gnuplot has none)
  bool title = true;                ///< titles on the figures (false: none, for a paper's caption)
  /// Size of a two-panel figure in pixels. A figure of one panel (cost.*) is 3/5 height_px high,
  /// one of k >= 2 stacked panels k/2 height_px (a controller's figure 3/2, states.* (n + 1)/2 for
  /// n states), the phase portrait width_px. Fonts and lines scale with width_px, so a size changes
  /// the resolution, not the layout. The default 1200 px (was 700) is the resolution a figure
  /// needs when it is shown at a page's text width (about 6.5 in: 185 px per inch, where 700 px
  /// gave a visibly pixelated 108) or at 600 px on a 2x screen; the PDF is this size at 192 px
  /// per inch, 6.25 in wide. A two-panel height of 1000 px gives a panel of 1200 x 500, about the
  /// paper's aspect for a time plot.
  int width_px = 1200;
  int height_px = 1000;
};

/// What WriteFigures() did.
struct PlotResult {
  bool drawn = false;                        ///< false when gnuplot is not available or failed on a figure
  std::vector<std::filesystem::path> files;  ///< figures written, in the order written
  std::string warning;                       ///< one line when figures or a format were skipped
};

/// The accumulated running cost of a run at its output points (paper, Section II-B):
/// c(t_k) = trapz over t_0..t_k of x'Q(x)x + u'R(x)u, so c(t_0) = 0 and c at the last point is
/// Run::cost_trapz for a run that reached t_final. Entries from the first point with a
/// non-finite x or u on are NaN. Size: run.t.size().
/// @throws std::invalid_argument when run.x or run.u does not match run.t in size, or the model
/// does not match the states (Model::Evaluate).
std::vector<double> AccumulatedCost(const Model& model, const Run& run);

/// Writes into dir (created if missing), for each format enabled in options (.png, .svg, .pdf):
///  - "<controller>.*" ("<controller>_2" for a repeated name): stacked panels over time: the
///    states (one panel per unit, below), the gains (K1..Kn for one input; for m > 1 one panel
///    per input i with its row K_i1..K_in: the rows have their inputs' units), and the inputs
///    applied to the plant (Run::u; one panel per unit) with the model's finite actuator limits
///    (Model::u_min, u_max) as thin dashed lines; a sampled or triggered run has a tick at each
///    gain update (Run::update_times) along the bottom of its gain and input panels; the title
///    gives the controller and its status ("diverged at t = 1.073" for a blow-up);
///  - "states.*": one panel per state, each overlaying that state of all controllers on its own
///    range, and a last panel with ||x(t)|| (Euclidean) of all controllers on a log axis (values
///    that are not positive and finite left out; at most 15 decades below the largest), left out
///    when the labels give the states different units;
///  - "cost.*": AccumulatedCost() of every controller over time;
///  - "phase.*", for a model of two states only: x2 against x1 of every controller, each start
///    marked by a ring.
/// Units: a label's unit is the text in the brackets that end it ("p [mm]": mm, detail::LabelUnit);
/// signals with the same unit (or all without one, as x1, x2) share a panel, so the paper's two
/// states are one panel as in its Figures 1 to 3, and millimetres never share an axis with amperes.
/// Axes and legends use Model::StateLabels() and InputLabels(), printed literally (no gnuplot
/// markup, quotes and backquotes escaped). Every curve has a colour, a dash type and point
/// markers at 8 evenly spaced times; in the overlays a controller has the same style in every
/// figure (the r-th run of the list the r-th style), with its markers shifted so that coincident
/// runs show both. options.title = false leaves every title out.
/// Every y range is one signal's (or one unit's) over every run, so a run is drawn whole to its
/// end, whatever its transient, with one exception: a run whose status is diverged sets the
/// ranges only up to where it leaves the plot, the first row where a state exceeds 10 times its
/// scale (the largest |x_i| of the runs that did not diverge and of every start, per state) or is
/// not finite; its curves run on off the panel and the titles say where the axes were cut.
/// An actuator limit within one data span of the inputs extends its panel's range; a farther one
/// is not drawn (no line outside its panel) and its legend entry says "off the axis".
/// Non-finite values are left out. Each figure is written under a temporary name
/// and renamed, so a file is either complete or absent.
/// When `options.gnuplot --version` does not run, returns drawn = false with a warning and
/// writes nothing. When gnuplot has no pdfcairo terminal, the PDFs are skipped with a warning
/// and drawn stays true.
/// @throws std::invalid_argument on a width or height below 100 pixels, a time limit that is not
/// finite and > 0, a controller name that
/// cannot name a file (empty, "..", with a slash) or runs whose sizes do not match the model.
/// When gnuplot fails on a figure (its exit code and first words in `warning`), that figure is
/// left out, nothing of it is left behind, the others are drawn and drawn = false.
/// A figure whose gnuplot runs past options.time_limit_s is left out in the same way, the warning
/// saying so. @throws WriteError (sdre/io/output.hpp) naming the path when a file cannot be written.
PlotResult WriteFigures(const std::filesystem::path& dir, const Model& model, const std::vector<Run>& runs,
                        const PlotOptions& options = {});

namespace detail {
/// The rows of a run the figures draw: all of them up to 4000; above, per bucket of 1/1000 of
/// the rows, the first and the rows of each state's least and largest value (up to 16 states),
/// in order, and the last row. (Exposed for its test.)
std::vector<std::size_t> PlotRows(const Run& run);

/// One figure as a gnuplot script: data blocks and drawing commands (repeated per format).
struct GnuplotFigure {
  std::string stem;   ///< file name without extension
  int height_px = 0;  ///< the figure's height (width: PlotOptions::width_px)
  std::string data;   ///< data blocks ($name << EOD ... EOD)
  std::string body;   ///< drawing commands
};
/// Draws each figure in every format of `options`, as WriteFigures() does (one gnuplot run per
/// figure, temporary names renamed when gnuplot succeeded, figures that fail left out and named
/// in the warning; without gnuplot, drawn = false and nothing written). Used by the sweep's
/// figures (sdre/io/sweep.hpp). @throws std::invalid_argument for a stem that cannot name a file.
PlotResult DrawGnuplotFigures(const std::filesystem::path& dir, const std::vector<GnuplotFigure>& figures,
                              const PlotOptions& options);
/// `text` as a gnuplot double-quoted string that prints it literally (a title; with a
/// noenhanced terminal, as DrawGnuplotFigures sets).
std::string GnuplotString(const std::string& text);
/// The unit of a display label: the text inside the brackets that end it ("p [mm]" -> "mm",
/// "cart speed v [m/s]" -> "m/s"), empty when it ends otherwise ("x1").
std::string LabelUnit(const std::string& label);
/// Indices of `labels` grouped by LabelUnit(), groups in the order of their first member.
std::vector<std::vector<int>> UnitGroups(const std::vector<std::string>& labels);
/// Panels of a controller's figure (state units + m gain panels + input units) and of states.*
/// (n, plus ||x|| when the states share a unit). A figure of k >= 2 panels is k/2 height_px high.
std::size_t RunFigurePanels(const Model& model);
std::size_t StatesFigurePanels(const Model& model);
/// At most this many update ticks are drawn per run.
inline constexpr std::size_t kMaxUpdateMarks = 2000;
/// The gain update instants a run's figure marks: Run::update_times of a sampled or triggered
/// run, thinned above kMaxUpdateMarks to the first update of each of kMaxUpdateMarks - 1 equal
/// slices of their span; none for the continuous mode.
std::vector<double> UpdateMarks(const Run& run);
/// The figures WriteFigures() draws, as scripts (exposed for its tests).
/// @throws std::invalid_argument as WriteFigures() does.
std::vector<GnuplotFigure> RunFigures(const Model& model, const std::vector<Run>& runs, const PlotOptions& options);
}  // namespace detail

}  // namespace sdre
