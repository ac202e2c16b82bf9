#pragma once
// The figure options `sdre run`, `sdre paper` and `sdre sweep` share: --figure-size WxH and
// --no-title, declared and parsed once so that the three commands accept and refuse the same text.

#include <sdre/io/plot.hpp>

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

namespace sdre::cli {

/// Registers --figure-size (into `size`) and --no-title (into `no_title`) on sub; `size_help`
/// says what the size is a size of for that command.
void AddFigureOptions(CLI::App* sub, std::optional<std::string>& size, bool& no_title, const std::string& size_help);

/// The PlotOptions of the two flags: --figure-size WIDTHxHEIGHT in whole pixels, each in
/// [100, 10000] (WriteFigures needs 100; a side beyond 10000 is a gigabyte-sized bitmap, not a
/// figure). @throws std::invalid_argument naming --figure-size and the text.
PlotOptions FigureOptions(const std::optional<std::string>& size, bool no_title);

}  // namespace sdre::cli
