#pragma once
/// @file
/// Output times written as text, as `--output-times` and `[simulation] output_times` take them:
/// a grid "from:step:to" (MATLAB's colon operator: from, from + step, ... up to to) or a list
/// "a,b,c". The simulation then reports its state at exactly these times (SimOptions::output_times).

#include <cstddef>
#include <string>
#include <vector>

namespace sdre {

/// At most this many output times (8 bytes each per state and input: a grid of 1e7 points over
/// a 4-state run is about a gigabyte of output).
constexpr std::size_t kMaxOutputTimes = 10'000'000;

/// Parses "from:step:to" or "a,b,c". A grid has step > 0 and from <= to; its points are
/// from + k step (computed by multiplication, not accumulation), k = 0, 1, ..., with the last one
/// set to `to` when it is within 1e-9 step of it. A list must be strictly increasing. Every
/// number must be finite.
/// @throws std::invalid_argument with a one-line reason that quotes the text.
std::vector<double> ParseOutputTimes(const std::string& text);

}  // namespace sdre
