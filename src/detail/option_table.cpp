// The option tables' shared pieces (util/option_table.hpp).
#include <sdre/util/option_table.hpp>

#include <cmath>
#include <cstdlib>
#include <sstream>

namespace sdre {

std::string OptionError::Message() const { return entry.empty() ? reason : key + "." + entry + ": " + reason; }

// The fewest significant digits (at most 17) that read back as v: a message shows the value the
// user wrote (1e-20, 0.1), never a rounded one (-0.000000) nor rounding noise (0.10000000000000001).
std::string ShowOptionNumber(double v) {
  std::string text;
  // Whole digits in full, as 17 digits showed them ("10", "1000000", not "1e+01").
  const double magnitude = std::abs(v);
  const int whole = magnitude >= 1.0 && magnitude < 1e17 ? static_cast<int>(std::floor(std::log10(magnitude))) + 1 : 1;
  for (int digits = whole; digits <= 17; ++digits) {
    std::ostringstream os;
    os.precision(digits);
    os << v;
    text = os.str();
    if (!std::isfinite(v) || std::strtod(text.c_str(), nullptr) == v) break;
  }
  return text;
}

double OptionNumber(const OptionValue& v) {
  if (const auto* i = std::get_if<long long>(&v)) return static_cast<double>(*i);
  return std::get<double>(v);
}

}  // namespace sdre
