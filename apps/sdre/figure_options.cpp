#include "figure_options.hpp"

#include <fmt/format.h>

#include <regex>
#include <stdexcept>
#include <utility>

namespace sdre::cli {

void AddFigureOptions(CLI::App* sub, std::optional<std::string>& size, bool& no_title, const std::string& size_help) {
  sub->add_option("--figure-size", size,
                  fmt::format("{}, WIDTHxHEIGHT (default {}x{}; each in [100, 10000])", size_help, PlotOptions{}.width_px,
                              PlotOptions{}.height_px));
  sub->add_flag("--no-title", no_title, "Draw the figures without titles (for a caption)");
}

PlotOptions FigureOptions(const std::optional<std::string>& size, bool no_title) {
  PlotOptions plot;
  plot.title = !no_title;
  if (!size) return plot;
  const std::string& text = *size;
  std::smatch m;
  static const std::regex kSize("([0-9]{1,6})x([0-9]{1,6})");
  if (!std::regex_match(text, m, kSize))
    throw std::invalid_argument("--figure-size: '" + text + "' is not WIDTHxHEIGHT in whole pixels (e.g. 1200x900)");
  const int w = std::stoi(m[1].str()), h = std::stoi(m[2].str());
  for (const auto& [what, v] : {std::pair{"width", w}, std::pair{"height", h}})
    if (v < 100 || v > 10000)
      throw std::invalid_argument(fmt::format("--figure-size: the {} in '{}' is {} pixels; it must be in [100, 10000]",
                                              what, text, v));
  plot.width_px = w;
  plot.height_px = h;
  return plot;
}

}  // namespace sdre::cli
