// The one number formatter (sdre/io/number_format.hpp) against the C library's printf, an
// independent implementation of the same conversions, and the exact format parsed back.
#include <sdre/io/number_format.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace {

using sdre::FormatNumber;
using sdre::NonFinite;
using sdre::Notation;
using sdre::NumberFormat;
namespace nf = sdre::number_format;

double FromBits(std::uint64_t bits) {
  double v;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

std::uint64_t BitsOf(double v) {
  std::uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  return bits;
}

std::string Printf(double v, const NumberFormat& f) {
  const char conversion = f.notation == Notation::kGeneral ? 'g' : f.notation == Notation::kFixed ? 'f' : 'e';
  const std::string spec = "%." + std::to_string(f.precision) + conversion;
  char buffer[512];
  std::snprintf(buffer, sizeof buffer, spec.c_str(), v);
  return buffer;
}

// Finite doubles over the whole range: random bit patterns (every exponent), and values near the
// places where %g switches form or rounding carries (9.9999995, 1e-5, 999999.5, ...).
std::vector<double> Samples() {
  std::mt19937_64 gen(20240517);
  std::vector<double> out = {0.0,    -0.0,      1.0,       -1.0,     0.1,      1e-4,    9.99995e-5, 1e-5,
                             999999.5, 1e6,     9.9999995, 0.5,      2.5,      1e22,    1e23,       5e-324,
                             std::numeric_limits<double>::max(), std::numeric_limits<double>::min(), 123456789.0,
                             0.30000000000000004, 2.6310600000000002e22, 9999.99999995, 1e4};
  while (out.size() < 20000) {
    const double v = FromBits(gen());
    if (std::isfinite(v)) out.push_back(v);
  }
  std::uniform_real_distribution<double> unit(-1e5, 1e5);
  for (int k = 0; k < 5000; ++k) out.push_back(unit(gen));
  return out;
}

TEST(NumberFormat, EveryNamedFormatGivesPrintfsDigits) {
  const std::vector<NumberFormat> formats = {nf::kExact,     nf::kExactUnsignedNan, nf::kShort,
                                             nf::kTable,     nf::kTableCount,       nf::kTableCost,
                                             nf::kTableLargeCost, nf::kTableTime,   nf::kTableSaturation,
                                             nf::kPlot,      nf::kPlotCommand};
  for (const NumberFormat& f : formats)
    for (const double v : Samples()) {
      if (f.notation == Notation::kFixed && std::abs(v) > 1e30) continue;  // (long, but the same)
      ASSERT_EQ(FormatNumber(v, f), Printf(v, f)) << "precision " << f.precision;
    }
}

TEST(NumberFormat, FixedNotationOfTheLargestDoubleFits) {
  const double v = std::numeric_limits<double>::max();
  EXPECT_EQ(FormatNumber(v, {Notation::kFixed, 100, NonFinite::kPrintf}), Printf(v, {Notation::kFixed, 100}));
  EXPECT_THROW(FormatNumber(1.0, {Notation::kGeneral, 101, NonFinite::kPrintf}), std::invalid_argument);
  EXPECT_THROW(FormatNumber(1.0, {Notation::kGeneral, -1, NonFinite::kPrintf}), std::invalid_argument);
}

TEST(NumberFormat, TheExactFormatParsesBackToTheSameBits) {
  for (const NumberFormat& f : {nf::kExact, nf::kExactUnsignedNan})
    for (const double v : Samples()) {
      const std::string text = FormatNumber(v, f);
      char* end = nullptr;
      const double back = std::strtod(text.c_str(), &end);
      ASSERT_EQ(*end, '\0') << text;
      ASSERT_EQ(BitsOf(back), BitsOf(v)) << text;
    }
}

TEST(NumberFormat, FewerDigitsDoNotRoundTripEverything) {
  // The property above is the 17 digits': 16 lose some doubles (so the test can tell).
  bool lost = false;
  for (const double v : Samples())
    lost = lost || std::strtod(FormatNumber(v, {Notation::kGeneral, 16, NonFinite::kPrintf}).c_str(), nullptr) != v;
  EXPECT_TRUE(lost);
}

TEST(NumberFormat, NonFiniteValuesAreSpelledAsEachOutputHasThem) {
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double negative_nan = std::copysign(nan, -1.0);
  // A run's CSV: printf's (the sign of a NaN kept).
  EXPECT_EQ(FormatNumber(inf, nf::kExact), "inf");
  EXPECT_EQ(FormatNumber(-inf, nf::kExact), "-inf");
  EXPECT_EQ(FormatNumber(nan, nf::kExact), "nan");
  EXPECT_EQ(FormatNumber(negative_nan, nf::kExact), Printf(negative_nan, nf::kExact));
  EXPECT_EQ(FormatNumber(negative_nan, nf::kExact), "-nan");
  // sweep.csv: every NaN "nan".
  EXPECT_EQ(FormatNumber(negative_nan, nf::kExactUnsignedNan), "nan");
  EXPECT_EQ(FormatNumber(-inf, nf::kExactUnsignedNan), "-inf");
  // The table: "n/a" for a value that is not there.
  EXPECT_EQ(FormatNumber(nan, nf::kTable), "n/a");
  EXPECT_EQ(FormatNumber(inf, nf::kTableCost), "inf");
  // A figure's data: gnuplot's missing point for all of them.
  for (const double v : {nan, negative_nan, inf, -inf}) EXPECT_EQ(FormatNumber(v, nf::kPlot), "NaN");
  EXPECT_EQ(FormatNumber(-inf, nf::kPlotCommand), "-inf");
}

TEST(NumberFormat, AppendNumberAppends) {
  std::string out = "t=";
  sdre::AppendNumber(out, 0.1, nf::kExact);
  EXPECT_EQ(out, "t=0.10000000000000001");
}

}  // namespace
