#include <sdre/io/number_format.hpp>

#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>
#include <system_error>

namespace sdre {
namespace {

// The largest text: %f of 1.8e308 with 100 decimals is 1 + 309 + 1 + 100 characters.
constexpr int kMaxPrecision = 100;
constexpr std::size_t kBufferSize = 512;

const char* NonFiniteText(double v, NonFinite how) {
  if (std::isinf(v)) return how == NonFinite::kMissing ? "NaN" : v > 0 ? "inf" : "-inf";
  switch (how) {
    case NonFinite::kPrintf: return std::signbit(v) ? "-nan" : "nan";
    case NonFinite::kUnsignedNan: return "nan";
    case NonFinite::kNotAvailable: return "n/a";
    case NonFinite::kMissing: return "NaN";
  }
  return "nan";
}

std::chars_format CharsFormat(Notation n) {
  switch (n) {
    case Notation::kFixed: return std::chars_format::fixed;
    case Notation::kScientific: return std::chars_format::scientific;
    case Notation::kGeneral: break;
  }
  return std::chars_format::general;
}

}  // namespace

void AppendNumber(std::string& out, double v, NumberFormat f) {
  if (f.precision < 0 || f.precision > kMaxPrecision)
    throw std::invalid_argument("FormatNumber: precision " + std::to_string(f.precision) + " is outside 0..100");
  if (!std::isfinite(v)) {
    out += NonFiniteText(v, f.non_finite);
    return;
  }
  char buffer[kBufferSize];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, v, CharsFormat(f.notation), f.precision);
  if (ec != std::errc()) throw std::logic_error("FormatNumber: the buffer is too small");  // cannot happen: see kBufferSize
  out.append(buffer, end);
}

std::string FormatNumber(double v, NumberFormat f) {
  std::string out;
  AppendNumber(out, v, f);
  return out;
}

}  // namespace sdre
