// The table of CareOptions' keys and the checks of CareOptions::IsValid as data
// (care_option_keys.hpp).
#include <sdre/linalg/care_option_keys.hpp>

#include <climits>
#include <cmath>
#include <limits>
#include <string>

namespace sdre {
namespace {

using Key = OptionKey<CareOptions>;
using Error = std::optional<OptionError>;

#define SDRE_NUMBER(member) \
  [](CareOptions& o, const OptionValue& v) -> Error { o.member = OptionNumber(v); return std::nullopt; }, \
  [](const CareOptions& o) -> OptionValue { return o.member; }
#define SDRE_INTEGER(member) \
  [](CareOptions& o, const OptionValue& v) -> Error { o.member = static_cast<int>(std::get<long long>(v)); return std::nullopt; }, \
  [](const CareOptions& o) -> OptionValue { return static_cast<long long>(o.member); }
#define SDRE_BOOL(member) \
  [](CareOptions& o, const OptionValue& v) -> Error { o.member = std::get<bool>(v); return std::nullopt; }, \
  [](const CareOptions& o) -> OptionValue { return o.member; }

Error SetMethod(CareOptions& o, const OptionValue& v) {
  const std::string& text = std::get<std::string>(v);
  if (const auto m = EnumFromName<CareMethod>(text)) {
    o.method = *m;
    return std::nullopt;
  }
  return OptionError{"method", "", std::nullopt, text, "unknown CARE method \"" + text + "\"; known: " + EnumNameList<CareMethod>()};
}

std::vector<Key> MakeKeys() {
  using T = OptionType;
  return {
      {"method", "", T::kEnum, "auto", "auto, schur, closed_form, newton, pencil", "the algorithm", 0, 0,
       "care.method", nullptr, &SetMethod, [](const CareOptions& o) -> OptionValue { return std::string(NameOf(o.method)); }},
      {"imaginary_axis_tolerance", "", T::kNumber, "1e-10", "finite, >= 0",
       "Hamiltonian eigenvalues this close to the axis (relative) count as on it", 0, 0,
       "care.imaginary_axis_tolerance", nullptr, SDRE_NUMBER(imaginary_axis_tolerance)},
      {"min_rcond", "", T::kNumber, "1e-13", "in [0, 1)", "the least rcond(U11) of an accepted Schur basis", 0, 0,
       "care.min_rcond", nullptr, SDRE_NUMBER(min_rcond)},
      {"stability_margin", "", T::kNumber, "4.4408920985006262e-16", "in [0, 1) (the default is 2 eps)",
       "max Re eig(A - BK) must be below -this ||A - BK||_F", 0, 0, "care.stability_margin", nullptr,
       SDRE_NUMBER(stability_margin)},
      {"axis_rounding_factor", "", T::kNumber, "1", "finite, >= 0 (0: off)",
       "refuse a solution whose closed loop is within this many rounding radii of the axis", 0, 0,
       "care.axis_rounding_factor", nullptr, SDRE_NUMBER(axis_rounding_factor)},
      {"warn_margin", "", T::kNumber, "1e-6", "in [0, 1)", "a solved equation closer to the axis than this warns", 0, 0,
       "care.warn_margin", nullptr, SDRE_NUMBER(warn_margin)},
      {"residual_tolerance", "", T::kNumber, "1e-8", "finite, > 0", "the largest relative residual accepted", 0, 0,
       "care.residual_tolerance", nullptr, SDRE_NUMBER(residual_tolerance)},
      {"scale", "", T::kBool, "true", "true, false", "scale the equation when the first solve fails", 0, 0,
       "care.scale", nullptr, SDRE_BOOL(scale)},
      {"balance", "", T::kBool, "true", "true, false", "balance the state coordinates first", 0, 0,
       "care.balance", nullptr, SDRE_BOOL(balance)},
      {"max_refinement_steps", "", T::kInteger, "8", ">= 0", "Newton refinement steps at most", INT_MIN, INT_MAX,
       "care.max_refinement_steps", nullptr, SDRE_INTEGER(max_refinement_steps)},
      {"refine_above", "", T::kNumber, "1e-14", ">= 0", "refine while the relative residual exceeds this", 0, 0,
       "care.refine_above", nullptr, SDRE_NUMBER(refine_above)},
      {"fast_path_residual", "", T::kNumber, "1e-13", "> 0",
       "the residual the closed forms and Newton must reach, else Schur", 0, 0, "care.fast_path_residual", nullptr,
       SDRE_NUMBER(fast_path_residual)},
      {"pencil_below_rcond", "", T::kNumber, "1e-6", "in [0, 1]", "auto: the extended pencil when rcond(R) is below this",
       0, 0, "care.pencil_below_rcond", nullptr, SDRE_NUMBER(pencil_below_rcond)},
      {"max_newton_iterations", "", T::kInteger, "8", ">= 1", "Newton-Kleinman iterations before it falls back",
       INT_MIN, INT_MAX, "care.max_newton_iterations", nullptr, SDRE_INTEGER(max_newton_iterations)},
  };
}

#undef SDRE_NUMBER
#undef SDRE_INTEGER
#undef SDRE_BOOL

OptionError At(const char* key, double value, const std::string& rule) {
  return {key, "", std::nullopt, ShowOptionNumber(value), std::string(key) + " must be " + rule + ", got " + ShowOptionNumber(value)};
}

bool Finite(double v) { return std::isfinite(v); }

}  // namespace

const std::vector<OptionKey<CareOptions>>& CareOptionKeys() {
  static const std::vector<Key> keys = MakeKeys();
  return keys;
}

const OptionKey<CareOptions>* FindCareOption(std::string_view name) {
  for (const Key& k : CareOptionKeys())
    if (k.name == name) return &k;
  return nullptr;
}

std::optional<OptionError> CheckCareOptions(const CareOptions& o) {
  if (!(o.imaginary_axis_tolerance >= 0.0) || !Finite(o.imaginary_axis_tolerance))
    return At("imaginary_axis_tolerance", o.imaginary_axis_tolerance, "finite and >= 0");
  if (!(o.min_rcond >= 0.0) || !(o.min_rcond < 1.0)) return At("min_rcond", o.min_rcond, "in [0, 1)");
  if (o.max_refinement_steps < 0) return At("max_refinement_steps", o.max_refinement_steps, ">= 0");
  if (!(o.refine_above >= 0.0)) return At("refine_above", o.refine_above, ">= 0");
  if (!(o.fast_path_residual > 0.0)) return At("fast_path_residual", o.fast_path_residual, "> 0");
  if (o.max_newton_iterations < 1) return At("max_newton_iterations", o.max_newton_iterations, ">= 1");
  if (!(o.pencil_below_rcond >= 0.0) || !(o.pencil_below_rcond <= 1.0))
    return At("pencil_below_rcond", o.pencil_below_rcond, "in [0, 1]");
  if (!(o.warn_margin >= 0.0) || !(o.warn_margin < 1.0)) return At("warn_margin", o.warn_margin, "in [0, 1)");
  if (!(o.stability_margin >= 0.0) || !(o.stability_margin < 1.0))
    return At("stability_margin", o.stability_margin, "in [0, 1)");
  if (!(o.axis_rounding_factor >= 0.0) || !Finite(o.axis_rounding_factor))
    return At("axis_rounding_factor", o.axis_rounding_factor, "finite and >= 0");
  if (!(o.residual_tolerance > 0.0) || !Finite(o.residual_tolerance))
    return At("residual_tolerance", o.residual_tolerance, "finite and > 0");
  return std::nullopt;
}

// The library's text form, for its callers (SolveCare, CareSolver): "CareOptions::" + the reason.
bool CareOptions::IsValid(std::string* why) const {
  const std::optional<OptionError> e = CheckCareOptions(*this);
  if (e && why != nullptr) *why = "CareOptions::" + e->Message();
  return !e;
}

}  // namespace sdre
