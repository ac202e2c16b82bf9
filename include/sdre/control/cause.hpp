#pragma once
/// @file
/// Why something failed, as the status of the part that failed: the integrator, the model at a
/// state, a CARE solve, an IRL solve, a pole placement. One spelling, "<part>.<status>", used by
/// the table, summary.json and the documentation: "care.not_stabilizable",
/// "integrator.tolerance_not_met", "irl.rank_deficient"; "none" when nothing failed.

#include <sdre/control/irl.hpp>
#include <sdre/control/learning.hpp>
#include <sdre/linalg/care.hpp>
#include <sdre/linalg/place.hpp>
#include <sdre/ode/trajectory.hpp>
#include <sdre/util/enum_names.hpp>

#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace sdre {

/// What the model could not give at a state.
enum class ModelFault {
  kNonFinite,  ///< A(x), B(x), Q(x) or R(x) has a NaN or infinite entry
  kInvalid,    ///< Q(x) or R(x) not symmetric, R(x) not positive definite
};

template <>
struct EnumNames<ModelFault> {
  static constexpr std::pair<ModelFault, std::string_view> kNames[] = {
      {ModelFault::kNonFinite, "non_finite"},
      {ModelFault::kInvalid, "invalid"},
  };
};

/// The status of the part that failed (see the file comment). A small value type.
class Cause {
 public:
  Cause() = default;
  Cause(IntegrationStatus s) : v_(s) {}  // NOLINT: a cause is any part's status
  Cause(ModelFault s) : v_(s) {}         // NOLINT
  Cause(CareStatus s) : v_(s) {}         // NOLINT
  Cause(IrlStatus s) : v_(s) {}          // NOLINT
  Cause(PlaceStatus s) : v_(s) {}        // NOLINT
  Cause(LearnStatus s) : v_(s) {}        // NOLINT

  bool none() const { return std::holds_alternative<std::monostate>(v_); }
  /// The part: "none", "integrator", "model", "care", "irl", "place".
  std::string_view part() const;
  /// "<part>.<status>", or "none".
  std::string Name() const;
  /// The wrapped status, when it is one of type T.
  template <typename T>
  std::optional<T> As() const {
    if (const T* p = std::get_if<T>(&v_)) return *p;
    return std::nullopt;
  }
  bool operator==(const Cause& o) const { return v_ == o.v_; }
  bool operator!=(const Cause& o) const { return !(v_ == o.v_); }

 private:
  std::variant<std::monostate, IntegrationStatus, ModelFault, CareStatus, IrlStatus, PlaceStatus, LearnStatus> v_;
};

/// Cause::Name().
inline std::string ToString(const Cause& c) { return c.Name(); }

/// Every spelling a cause can have (the "not_run" states left out), for the documentation.
std::vector<std::string> AllCauseNames();

}  // namespace sdre
