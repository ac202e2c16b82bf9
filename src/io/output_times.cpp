#include <sdre/io/output_times.hpp>

#include <charconv>
#include <cmath>
#include <stdexcept>

namespace sdre {
namespace {

std::string Trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

std::vector<std::string> Split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (;;) {
    const auto at = s.find(sep, start);
    out.push_back(Trim(s.substr(start, at == std::string::npos ? std::string::npos : at - start)));
    if (at == std::string::npos) return out;
    start = at + 1;
  }
}

double Number(const std::string& item, const std::string& text, const char* what) {
  double v = 0.0;
  const char* end = item.data() + item.size();
  const auto [ptr, ec] = std::from_chars(item.data(), end, v);
  if (item.empty() || ec != std::errc() || ptr != end || !std::isfinite(v))
    throw std::invalid_argument("'" + text + "': " + what + " '" + item + "' is not a finite number (write from:step:to, e.g. 0:0.1:10, or a list a,b,c)");
  return v;
}

}  // namespace

std::vector<double> ParseOutputTimes(const std::string& text) {
  if (Trim(text).empty()) throw std::invalid_argument("an empty list of output times (write from:step:to, e.g. 0:0.1:10, or a list a,b,c)");
  if (text.find(':') != std::string::npos) {
    const std::vector<std::string> parts = Split(text, ':');
    if (parts.size() != 3)
      throw std::invalid_argument("'" + text + "': a grid is from:step:to (three numbers), got " + std::to_string(parts.size()) + " parts");
    const double from = Number(parts[0], text, "from"), step = Number(parts[1], text, "step"),
                 to = Number(parts[2], text, "to");
    if (!(step > 0.0)) throw std::invalid_argument("'" + text + "': the step must be > 0");
    if (!(from <= to)) throw std::invalid_argument("'" + text + "': from must not exceed to");
    const double intervals = std::floor((to - from) / step + 1e-9);
    if (!(intervals + 1.0 <= static_cast<double>(kMaxOutputTimes)))
      throw std::invalid_argument("'" + text + "': " + std::to_string(intervals + 1.0) + " points, more than the limit of " +
                                  std::to_string(kMaxOutputTimes));
    const auto count = static_cast<std::size_t>(intervals) + 1;
    std::vector<double> out(count);
    for (std::size_t k = 0; k < count; ++k) out[k] = from + static_cast<double>(k) * step;
    if (std::abs(out.back() - to) <= 1e-9 * step) out.back() = to;
    // (the rounding of from + k step can never reorder points: step > 0 and k grows)
    return out;
  }
  const std::vector<std::string> items = Split(text, ',');
  if (items.size() > kMaxOutputTimes)
    throw std::invalid_argument("'" + text.substr(0, 40) + "...': more than " + std::to_string(kMaxOutputTimes) + " output times");
  std::vector<double> out;
  out.reserve(items.size());
  for (const std::string& item : items) {
    out.push_back(Number(item, text, "the time"));
    if (out.size() > 1 && !(out.back() > out[out.size() - 2]))
      throw std::invalid_argument("'" + text + "': the times must be strictly increasing, but " + item + " follows " + items[out.size() - 2]);
  }
  return out;
}

}  // namespace sdre
