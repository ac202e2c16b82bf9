#pragma once
/// @file
/// The one number formatter of the outputs: every double that sdre writes into a file or a table
/// goes through FormatNumber() or AppendNumber() with a named format, so that one output's digits
/// are chosen in one place and two outputs that write a quantity differently say so by name.
/// The digits are printf's (the C standard's %g, %f, %e with a precision, through std::to_chars,
/// which is specified to give exactly them, correctly rounded, on every platform); only the
/// spelling of non-finite values differs between the formats, as the files have always had it.

#include <string>

namespace sdre {

/// printf's conversions: %g (significant digits, exponent form outside [1e-4, 10^precision),
/// trailing zeros dropped), %f (digits after the point), %e (one digit, the point, `precision`
/// digits, an exponent of at least two digits).
enum class Notation { kGeneral, kFixed, kScientific };

/// How a value that is not finite is written.
enum class NonFinite {
  kPrintf,       ///< printf's: "inf", "-inf", "nan", "-nan" (a NaN keeps its sign bit)
  kUnsignedNan,  ///< "inf", "-inf", "nan" for every NaN
  kNotAvailable, ///< "inf", "-inf", "n/a" for every NaN (the terminal table)
  kMissing,      ///< "NaN" for every non-finite value (gnuplot's missing point: a gap in the line)
};

/// A number's format: the notation, its precision (significant digits for kGeneral, digits after
/// the point otherwise; 0 to 100) and the spelling of non-finite values.
struct NumberFormat {
  Notation notation = Notation::kGeneral;
  int precision = 6;
  NonFinite non_finite = NonFinite::kPrintf;
};

/// The formats of sdre's outputs, by what they are for.
namespace number_format {
/// 17 significant digits: parsed back (strtod, std::from_chars, Python's float) it gives the same
/// double, so a file holds the bits. A run's CSV (RunCsv).
inline constexpr NumberFormat kExact{Notation::kGeneral, 17, NonFinite::kPrintf};
/// kExact with every NaN "nan": sweep.csv, timing.csv and the sweep's messages (two sweeps are
/// compared byte for byte, and a NaN's sign is not a property of the point).
inline constexpr NumberFormat kExactUnsignedNan{Notation::kGeneral, 17, NonFinite::kUnsignedNan};
/// 6 significant digits, printf's %g: settings in the table's header ("RelTol 0.001").
inline constexpr NumberFormat kShort{Notation::kGeneral, 6, NonFinite::kPrintf};
/// A table cell of 6 significant digits, "n/a" for a value that is not available (NaN).
inline constexpr NumberFormat kTable{Notation::kGeneral, 6, NonFinite::kNotAvailable};
/// A count held in a double (a diagnostic such as care_solves) in the table: no decimals.
inline constexpr NumberFormat kTableCount{Notation::kFixed, 0, NonFinite::kPrintf};
/// A cost in the table below 1e4: 7 decimals, as the paper's Table I.
inline constexpr NumberFormat kTableCost{Notation::kFixed, 7, NonFinite::kNotAvailable};
/// A cost in the table from 1e4 on: exponent form, so that it keeps to its column.
inline constexpr NumberFormat kTableLargeCost{Notation::kScientific, 6, NonFinite::kNotAvailable};
/// A time in the table: 4 significant digits in exponent form.
inline constexpr NumberFormat kTableTime{Notation::kScientific, 3, NonFinite::kNotAvailable};
/// A saturation time in the table.
inline constexpr NumberFormat kTableSaturation{Notation::kGeneral, 4, NonFinite::kNotAvailable};
/// A figure's data and ranges: 10 significant digits (far below a pixel), "NaN" for a point that
/// is not drawn.
inline constexpr NumberFormat kPlot{Notation::kGeneral, 10, NonFinite::kMissing};
/// A number in a figure's commands (a range's end, a line's position): kPlot's digits, printf's
/// spelling (a range is finite; an overflow shows as "inf", not as a missing point).
inline constexpr NumberFormat kPlotCommand{Notation::kGeneral, 10, NonFinite::kPrintf};
}  // namespace number_format

/// `v` in format `f`. @throws std::invalid_argument for a precision outside 0..100.
std::string FormatNumber(double v, NumberFormat f);

/// Appends FormatNumber(v, f) to `out` without a temporary string (the CSV writers' loop).
void AppendNumber(std::string& out, double v, NumberFormat f);

}  // namespace sdre
