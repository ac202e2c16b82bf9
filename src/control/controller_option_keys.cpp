// The keys of [controllers.sdre] and [controllers.irl_sdre], and the checks of SdreSpec,
// IrlOptions and IrlSdreSpec as data (controller_option_keys.hpp).
#include <sdre/control/controller_option_keys.hpp>

#include <sdre/linalg/care_option_keys.hpp>
#include <sdre/util/did_you_mean.hpp>

#include <algorithm>
#include <climits>
#include <cmath>
#include <stdexcept>
#include <string>

namespace sdre {
namespace {

using Error = std::optional<OptionError>;
using T = OptionType;

// ---- [controllers.sdre] ----

Error SetCareMethod(SdreSpec& s, const OptionValue& v) {
  const std::string& m = std::get<std::string>(v);
  const auto method = EnumFromName<CareMethod>(m);
  // Newton-Kleinman needs a start: in a controller that is the previous point's P.
  if (!method || *method == CareMethod::kNewton)
    return OptionError{"care_method", "", std::nullopt, m,
                       "unknown CARE method \"" + m + "\"; " +
                           (method ? std::string() : DidYouMean(m, {"auto", "schur", "closed_form", "pencil"})) +
                           "known: \"auto\", \"schur\", \"closed_form\", \"pencil\" (Newton-Kleinman is "
                           "warm_start = true)"};
  s.care.method = *method;
  return std::nullopt;
}

std::vector<OptionKey<SdreSpec>> MakeSdreKeys() {
  return {
      {"residual_tolerance", "", T::kNumber, "1e-8", "finite, > 0",
       "the largest relative residual of the CARE accepted (CareOptions::residual_tolerance)", 0, 0,
       "care.residual_tolerance", nullptr,
       [](SdreSpec& s, const OptionValue& v) -> Error {
         s.care.residual_tolerance = OptionNumber(v);
         return std::nullopt;
       },
       [](const SdreSpec& s) -> OptionValue { return s.care.residual_tolerance; }},
      {"care_method", "", T::kEnum, "auto", "auto, schur, closed_form, pencil", "the CARE method (CareOptions::method)",
       0, 0, "care.method", nullptr, &SetCareMethod,
       [](const SdreSpec& s) -> OptionValue { return std::string(NameOf(s.care.method)); }},
      {"warm_start", "", T::kBool, "false", "true, false",
       "start Newton-Kleinman from the previous state's P", 0, 0, "warm_start", nullptr,
       [](SdreSpec& s, const OptionValue& v) -> Error {
         s.warm_start = std::get<bool>(v) ? CareWarmStart::kPreviousSolution : CareWarmStart::kNone;
         return std::nullopt;
       },
       [](const SdreSpec& s) -> OptionValue { return s.warm_start == CareWarmStart::kPreviousSolution; }},
  };
}

// ---- [controllers.irl_sdre] ----

bool Paper(const IrlSdreSpec& s) { return s.learner == IrlLearner::kPaper; }
bool RealTime(const IrlSdreSpec& s) { return s.learner != IrlLearner::kPaper; }

Error SetLearner(IrlSdreSpec& s, const OptionValue& v) {
  const std::string& name = std::get<std::string>(v);
  const auto learner = EnumFromName<IrlLearner>(name);
  if (!learner)
    return OptionError{"learner", "", std::nullopt, name,
                       "unknown learner \"" + name + "\"; known: " + EnumNameList<IrlLearner>()};
  s.learner = *learner;
  return std::nullopt;
}

Error SetVariant(IrlSdreSpec& s, const OptionValue& v) {
  const std::string& variant = std::get<std::string>(v);
  if (variant == "rk4") {
    const IrlLearner learner = s.learner;
    s = IrlSdreSpec::Rk4Variant();
    s.learner = learner;
  } else if (variant != "paper") {
    return OptionError{"variant", "", std::nullopt, variant,
                       "unknown variant \"" + variant +
                           "\"; known: \"paper\" (Euler data, the paper's trapz), \"rk4\" (RK4 data)"};
  }
  return std::nullopt;
}

std::vector<double> Flat(const Eigen::MatrixXd& m) {
  std::vector<double> out;
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) out.push_back(m(i, j));
  return out;
}

// A member of the spec as a number or an integer key: the setter and getter.
#define SDRE_NUMBER(member) \
  [](IrlSdreSpec& s, const OptionValue& v) -> Error { s.member = OptionNumber(v); return std::nullopt; }, \
  [](const IrlSdreSpec& s) -> OptionValue { return s.member; }
#define SDRE_INTEGER(member) \
  [](IrlSdreSpec& s, const OptionValue& v) -> Error { s.member = static_cast<int>(std::get<long long>(v)); return std::nullopt; }, \
  [](const IrlSdreSpec& s) -> OptionValue { return static_cast<long long>(s.member); }

std::vector<OptionKey<IrlSdreSpec>> MakeIrlKeys() {
  const long long lo = INT_MIN, hi = INT_MAX;
  return {
      {"learner", "--learner", T::kEnum, "known_b", "paper, known_b, model_free", "the learner that answers a gain request",
       0, 0, "learner", nullptr, &SetLearner,
       [](const IrlSdreSpec& s) -> OptionValue { return std::string(NameOf(s.learner)); }},
      {"variant", "", T::kEnum, "paper", "paper, rk4", "the paper learner's data: Euler and the paper's trapz, or RK4",
       0, 0, "", &Paper, &SetVariant,
       [](const IrlSdreSpec& s) -> OptionValue {
         return std::string(s.source == IrlDataSourceKind::kRk4LocalModel ? "rk4" : "paper");
       }},
      {"iterations", "--irl-iterations", T::kInteger, "3", "in [1, 100000]", "iterations per gain request (fixed count)",
       lo, hi, "rt.iterations", &RealTime, SDRE_INTEGER(rt.iterations)},
      {"max_iterations", "", T::kInteger, "100", "in [1, 100000]", "policy iterations per request at most", lo, hi,
       "irl.max_iterations", &Paper, SDRE_INTEGER(irl.max_iterations)},
      {"max_iterations", "", T::kInteger, "30", "in [1, 100000]",
       "the cap of the tolerance mode and of a request that iterates to convergence", lo, hi, "rt.max_iterations",
       &RealTime, SDRE_INTEGER(rt.max_iterations)},
      {"rollouts", "", T::kInteger, "automatic", ">= n(n+1)/2, at most 100000 (0: automatic)",
       "rollouts per iteration", lo, hi, "irl.rollouts", &Paper, SDRE_INTEGER(irl.rollouts)},
      {"rollouts", "", T::kInteger, "automatic", ">= n(n+1)/2, at most 100000 (0: automatic)",
       "rollout starts per request", lo, hi, "rt.rollouts", &RealTime, SDRE_INTEGER(rt.rollouts)},
      {"sample_time", "", T::kNumber, "0.001", "finite, > 0", "Ts of the rollouts", 0, 0, "irl.sample_time", &Paper,
       SDRE_NUMBER(irl.sample_time)},
      {"window", "", T::kNumber, "0.1", "finite, a whole number of sample_time", "T, the length of one rollout", 0, 0,
       "irl.window", &Paper, SDRE_NUMBER(irl.window)},
      {"window", "", T::kNumber, "automatic", ">= 0 (0: automatic)", "the window of the frozen model's data", 0, 0,
       "rt.window", &RealTime, SDRE_NUMBER(rt.window)},
      {"steps", "", T::kInteger, "automatic", "in [0, 100000] (0: automatic)", "RK4 steps per window", lo, hi,
       "rt.steps", &RealTime, SDRE_INTEGER(rt.steps)},
      {"noise", "", T::kNumber, "0.01", "finite, >= 0", "standard deviation of the exploration added to u", 0, 0,
       "irl.noise", &Paper, SDRE_NUMBER(irl.noise)},
      {"exploration", "", T::kNumber, "1", "finite, >= 0 (> 0 for model_free)",
       "model_free: the peak of the sum of sinusoids", 0, 0, "rt.exploration", &RealTime, SDRE_NUMBER(rt.exploration)},
      {"tolerance", "--irl-tolerance", T::kNumber, "1e-4", "finite, > 0", "stop when ||K_{j+1} - K_j||_2 < tolerance",
       0, 0, "irl.tolerance", &Paper, SDRE_NUMBER(irl.tolerance)},
      {"tolerance", "--irl-tolerance", T::kNumber, "0", "finite, >= 0 (0: a fixed number of iterations)",
       "iterate to ||dK||_F <= tolerance max(1, ||K||_F) instead of a fixed count", 0, 0, "rt.tolerance", &RealTime,
       SDRE_NUMBER(rt.tolerance)},
      {"initial_poles", "", T::kNumbers, "automatic", "n numbers < 0", "the poles of the first gain", 0, 0,
       "initial_poles", nullptr,
       [](IrlSdreSpec& s, const OptionValue& v) -> Error {
         s.initial_poles = std::get<std::vector<double>>(v);
         return std::nullopt;
       },
       [](const IrlSdreSpec& s) -> OptionValue { return s.initial_poles; }},
      // Read by IrlSdreSpec::Read itself (its shape needs n); get gives its entries row by row.
      {"initial_gain", "", T::kRows, "none", "m x n, finite", "a stabilizing first gain instead of pole placement", 0, 0,
       "initial_gain", &RealTime, nullptr, [](const IrlSdreSpec& s) -> OptionValue { return Flat(s.initial_gain); }},
      {"seed", "", T::kInteger, "1", ">= 0", "the seed of the draws", 0, LLONG_MAX, "seed", nullptr,
       [](IrlSdreSpec& s, const OptionValue& v) -> Error {
         s.seed = static_cast<std::uint64_t>(std::get<long long>(v));
         return std::nullopt;
       },
       [](const IrlSdreSpec& s) -> OptionValue { return static_cast<long long>(s.seed); }},
      {"max_rollout_samples", "", T::kNumber, "5e7", "in [1, 1e13]", "the learning budget of the whole run", 0, 0,
       "max_rollout_samples", &Paper, SDRE_NUMBER(max_rollout_samples)},
  };
}

#undef SDRE_NUMBER
#undef SDRE_INTEGER

// ---- the checks ----

OptionError At(const std::string& key, const std::string& value, std::string reason) {
  return {key, "", std::nullopt, value, std::move(reason)};
}
OptionError AtNumber(const std::string& key, double v, const std::string& rule) {
  return At(key, ShowOptionNumber(v), key + " must be " + rule + ", got " + ShowOptionNumber(v));
}
OptionError AtInteger(const std::string& key, long long v, const std::string& rule) {
  return At(key, std::to_string(v), key + " must be " + rule + ", got " + std::to_string(v));
}
bool Finite(double v) { return std::isfinite(v); }

// The real-time learners' options (known_b, model_free) for n states.
Error CheckRealTime(const IrlSdreSpec& spec, int n) {
  const RealTimeIrlOptions& r = spec.rt;
  if (r.iterations < 1) return AtInteger("iterations", r.iterations, ">= 1");
  if (!(r.tolerance >= 0.0) || !Finite(r.tolerance))
    return AtNumber("tolerance", r.tolerance, ">= 0 (0: a fixed number of iterations)");
  if (r.max_iterations < 1) return AtInteger("max_iterations", r.max_iterations, ">= 1");
  if (!(r.window >= 0.0) || !Finite(r.window)) return AtNumber("window", r.window, "> 0 (0: automatic)");
  if (r.steps < 0) return AtInteger("steps", r.steps, ">= 1 (0: automatic)");
  if (!(r.exploration >= 0.0) || !Finite(r.exploration)) return AtNumber("exploration", r.exploration, ">= 0");
  const int n1 = n * (n + 1) / 2;
  if (n > 0 && r.rollouts != 0 && r.rollouts < n1)
    return AtInteger("rollouts", r.rollouts, ">= n(n+1)/2 = " + std::to_string(n1) + " (0: automatic)");
  // Bounded work per request (as the paper learner's limits): the data are rollouts x steps
  // RK4 steps, the iterations at most max_iterations.
  if (r.rollouts > IrlOptions::kMaxRollouts)
    return AtInteger("rollouts", r.rollouts, "at most " + std::to_string(IrlOptions::kMaxRollouts));
  if (r.steps > 100000) return AtInteger("steps", r.steps, "at most 100000");
  if (static_cast<double>(std::max(r.rollouts, 1)) * std::max(r.steps, 1) > IrlOptions::kMaxDataPoints)
    return At("rollouts", std::to_string(r.rollouts),
              "rollouts x steps must be at most " + std::to_string(static_cast<long>(IrlOptions::kMaxDataPoints)) +
                  " (the RK4 steps of one request), got " + std::to_string(r.rollouts) + " x " + std::to_string(r.steps));
  for (const auto& [key, v] : {std::pair{"iterations", r.iterations}, std::pair{"max_iterations", r.max_iterations}})
    if (v > IrlOptions::kMaxIterations)
      return At(key, std::to_string(v),
                "iterations and max_iterations must be at most " + std::to_string(IrlOptions::kMaxIterations) +
                    ", got " + key + " = " + std::to_string(v));
  if (spec.learner == IrlLearner::kModelFree && r.exploration == 0.0)
    return At("exploration", "0",
              "exploration must be > 0 for learner = \"model_free\" (without it the data cannot determine K)");
  return std::nullopt;
}

}  // namespace

const std::vector<OptionKey<SdreSpec>>& SdreSpecKeys() {
  static const std::vector<OptionKey<SdreSpec>> keys = MakeSdreKeys();
  return keys;
}

const std::vector<OptionKey<IrlSdreSpec>>& IrlSdreSpecKeys() {
  static const std::vector<OptionKey<IrlSdreSpec>> keys = MakeIrlKeys();
  return keys;
}

std::optional<OptionError> CheckSdreSpec(const SdreSpec& spec, int) { return CheckCareOptions(spec.care); }

std::optional<OptionError> CheckIrlOptions(const IrlOptions& o, int n) {
  const int unknowns = n * (n + 1) / 2;
  if (o.max_iterations < 1) return AtInteger("max_iterations", o.max_iterations, ">= 1");
  if (o.rollouts < unknowns)
    return AtInteger("rollouts", o.rollouts, ">= n(n+1)/2 = " + std::to_string(unknowns) + " to identify P");
  if (!(o.sample_time > 0.0) || !Finite(o.sample_time)) return AtNumber("sample_time", o.sample_time, "finite and > 0");
  if (!(o.window >= o.sample_time) || !Finite(o.window)) return AtNumber("window", o.window, "finite and >= sample_time");
  const double ratio = o.window / o.sample_time;
  if (std::abs(ratio - std::round(ratio)) > 1e-9 * ratio)
    return At("window", ShowOptionNumber(o.window),
              "window must be a whole number of sample_time, got window = " + ShowOptionNumber(o.window) +
                  ", sample_time = " + ShowOptionNumber(o.sample_time));
  // Bounded work per request: the data of one IRL solve are rollouts x samples points (the
  // paper's 15 x 100; a limit 600x that, so a mistyped value is an error, not hours of work).
  if (o.rollouts > IrlOptions::kMaxRollouts)
    return AtInteger("rollouts", o.rollouts, "at most " + std::to_string(IrlOptions::kMaxRollouts));
  if (static_cast<double>(o.rollouts) * ratio > IrlOptions::kMaxDataPoints)
    return At("rollouts", std::to_string(o.rollouts),
              "rollouts x window / sample_time must be at most " +
                  std::to_string(static_cast<long>(IrlOptions::kMaxDataPoints)) + " (the data points of one request), got " +
                  std::to_string(o.rollouts) + " x " + ShowOptionNumber(ratio));
  if (o.max_iterations > IrlOptions::kMaxIterations)
    return AtInteger("max_iterations", o.max_iterations, "at most " + std::to_string(IrlOptions::kMaxIterations));
  if (o.quadrature == IrlQuadrature::kPaperTrapz && o.Samples() < 3)
    return At("window", ShowOptionNumber(o.window), "the paper quadrature needs window >= 2 sample_time, got window = " +
                                                        ShowOptionNumber(o.window) + ", sample_time = " +
                                                        ShowOptionNumber(o.sample_time));
  if (!(o.noise >= 0.0) || !Finite(o.noise)) return AtNumber("noise", o.noise, "finite and >= 0");
  if (!(o.tolerance > 0.0) || !Finite(o.tolerance)) return AtNumber("tolerance", o.tolerance, "finite and > 0");
  if (!(o.rank_tolerance > 0.0 && o.rank_tolerance < 1.0)) return AtNumber("rank_tolerance", o.rank_tolerance, "in (0, 1)");
  return std::nullopt;
}

std::optional<OptionError> CheckIrlSdreSpec(const IrlSdreSpec& s, int n) {
  if (s.learner == IrlLearner::kPaper) {
    if (n > 0)
      if (Error e = CheckIrlOptions(s.PaperOptions(n), n)) return e;
    if (!(s.max_rollout_samples >= 1.0 && s.max_rollout_samples <= IrlSdreSpec::kMaxMaxRolloutSamples))
      return AtNumber("max_rollout_samples", s.max_rollout_samples, "in [1, 1e13]");
  } else if (Error e = CheckRealTime(s, n)) {
    return e;
  }
  if (n > 0 && s.initial_gain.size() > 0 && (s.initial_gain.cols() != n || !s.initial_gain.allFinite()))
    return At("initial_gain", std::to_string(s.initial_gain.rows()) + " x " + std::to_string(s.initial_gain.cols()),
              "initial_gain must be a finite m x " + std::to_string(n) + " matrix, got " +
                  std::to_string(s.initial_gain.rows()) + " x " + std::to_string(s.initial_gain.cols()));
  if (n > 0 && !s.initial_poles.empty() && static_cast<int>(s.initial_poles.size()) != n)
    return At("initial_poles", std::to_string(s.initial_poles.size()) + " entries",
              "initial_poles must have " + std::to_string(n) + " entries, got " + std::to_string(s.initial_poles.size()));
  if (s.source == IrlDataSourceKind::kEulerLocalModel && s.irl.quadrature == IrlQuadrature::kSource)
    return At("irl.quadrature", "source", "quadrature = source needs the rk4 data source");
  return std::nullopt;
}

namespace detail {

OptionValue ReadSettingValue(const SettingsTable& t, std::string_view name, OptionType type, long long min, long long max) {
  switch (type) {
    case OptionType::kNumber: return t.Number(name);
    case OptionType::kInteger: return t.Integer(name, min, max);
    case OptionType::kBool: return t.Bool(name);
    case OptionType::kEnum: return t.String(name);
    case OptionType::kNumbers: return t.Numbers(name);
    default: break;  // the [simulation] table's own types, and kRows, which its reader reads
  }
  throw std::logic_error("ReadSettingValue: key " + std::string(name) + " has a type a controller table does not read");
}

}  // namespace detail

}  // namespace sdre
