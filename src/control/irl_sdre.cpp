#include <sdre/control/irl_sdre.hpp>

#include <sdre/control/data_source.hpp>
#include <sdre/control/random.hpp>
#include <sdre/linalg/place.hpp>

#include <algorithm>
#include <climits>
#include <limits>
#include <optional>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "control/irl_realtime.hpp"
#include "detail/checks.hpp"

namespace sdre {

IrlSdreSpec IrlSdreSpec::Rk4Variant() {
  IrlSdreSpec s;
  s.source = IrlDataSourceKind::kRk4LocalModel;
  s.irl.quadrature = IrlQuadrature::kSource;
  return s;
}

IrlSdreSpec IrlSdreSpec::ScenarioDefaults() {
  IrlSdreSpec s;
  s.learner = IrlLearner::kKnownB;
  return s;
}

namespace {

std::string Join(const std::vector<std::string>& words) {
  std::string out;
  for (const std::string& w : words) out += (out.empty() ? "" : ", ") + w;
  return out;
}

// The learner a table asks for: its `learner`, else the paper's when it sets a key of the
// paper's learner alone, else the scenario default.
IrlLearner LearnerOf(const SettingsTable& t) {
  if (t.Has("learner")) {
    const std::string name = t.String("learner");
    const auto learner = EnumFromName<IrlLearner>(name);
    if (!learner) t.Fail("learner", "unknown learner \"" + name + "\"; known: " + EnumNameList<IrlLearner>());
    return *learner;
  }
  for (const std::string& key : IrlSdreSpec::PaperOnlyKeys())
    if (t.Has(key)) return IrlLearner::kPaper;
  return IrlSdreSpec::ScenarioDefaults().learner;
}

}  // namespace

IrlSdreSpec IrlSdreSpec::Read(const SettingsTable& t, int n) {
  IrlSdreSpec s;
  s.learner = LearnerOf(t);
  const bool paper = s.learner == IrlLearner::kPaper;
  // Keys of one kind of learner only: named when given to the other (only with an explicit
  // learner: a paper-only key without one asks for the paper's learner).
  for (const std::string& key : PaperOnlyKeys())
    if (!paper && t.Has(key))
      t.Fail(key, std::string("is a setting of learner = \"paper\" only (this is \"") + NameOf(s.learner).data() + "\")");
  for (const char* key : {"iterations", "steps", "exploration", "initial_gain"})
    if (paper && t.Has(key))
      t.Fail(key, std::string("is a setting of the learners \"known_b\" and \"model_free\" (the paper's learner iterates to "
                              "its tolerance; see max_iterations)") +
                      (t.Has("learner") ? "" : "; this table asks for the paper's learner by setting one of " +
                                                   Join(PaperOnlyKeys())));
  if (t.Has("variant")) {
    const std::string variant = t.String("variant");
    if (variant == "rk4")
      s = IrlSdreSpec::Rk4Variant();
    else if (variant != "paper")
      t.Fail("variant", "unknown variant \"" + variant +
                            "\"; known: \"paper\" (Euler data, the paper's trapz), \"rk4\" (RK4 data)");
  }
  const auto number = [&](const char* key, double& into) {
    if (t.Has(key)) into = t.Number(key);
  };
  const auto integer = [&](const char* key, int& into) {
    if (t.Has(key)) into = static_cast<int>(t.Integer(key, INT_MIN, INT_MAX));
  };
  if (paper) {
    integer("max_iterations", s.irl.max_iterations);
    integer("rollouts", s.irl.rollouts);
    number("sample_time", s.irl.sample_time);
    number("window", s.irl.window);
    number("noise", s.irl.noise);
    number("tolerance", s.irl.tolerance);
  } else {
    integer("iterations", s.rt.iterations);
    integer("max_iterations", s.rt.max_iterations);
    integer("rollouts", s.rt.rollouts);
    integer("steps", s.rt.steps);
    number("window", s.rt.window);
    number("tolerance", s.rt.tolerance);
    number("exploration", s.rt.exploration);
  }
  if (t.Has("max_rollout_samples")) s.max_rollout_samples = t.Number("max_rollout_samples");
  if (t.Has("seed")) s.seed = static_cast<std::uint64_t>(t.Integer("seed", 0, LLONG_MAX));
  if (t.Has("initial_poles")) {
    s.initial_poles = t.Numbers("initial_poles");
    if (static_cast<int>(s.initial_poles.size()) != n)
      t.Fail("initial_poles", "must have one pole per state (" + std::to_string(n) + "), got " +
                                  std::to_string(s.initial_poles.size()));
    for (std::size_t i = 0; i < s.initial_poles.size(); ++i)
      if (!(s.initial_poles[i] < 0.0)) {
        std::ostringstream os;
        os << "the poles of the initial gain must be < 0 (stable), got " << s.initial_poles[i];
        t.FailAt("initial_poles", i, os.str());
      }
  }
  if (t.Has("initial_gain")) {
    const std::vector<std::vector<double>> rows = t.Rows("initial_gain");
    if (rows.front().size() != static_cast<std::size_t>(n))
      t.Fail("initial_gain", "must be m x n with n = " + std::to_string(n) + " columns, got " +
                                 std::to_string(rows.front().size()));
    s.initial_gain.resize(static_cast<Eigen::Index>(rows.size()), n);
    for (std::size_t i = 0; i < rows.size(); ++i)
      for (int j = 0; j < n; ++j) s.initial_gain(static_cast<Eigen::Index>(i), j) = rows[i][static_cast<std::size_t>(j)];
  }
  std::string why;
  if (!s.IsValid(n, &why)) t.FailOptions(Keys(), why);
  return s;
}

void IrlSdreSpec::CheckInputs(const SettingsTable& t, int m) const {
  if (m <= 1) return;
  const std::vector<double>& p = initial_poles;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j)
      if (p[i] == p[j]) {
        std::ostringstream os;
        os << "several inputs (m = " << m << ") need distinct poles for the initial gain, but initial_poles[" << i
           << "] = initial_poles[" << j << "] = " << p[i];
        t.FailAt("initial_poles", j, os.str());
      }
}

std::vector<ControllerFlag> IrlSdreSpec::Flags() {
  return {{"--learner", "IRL-SDRE's learner: " + EnumNameList<IrlLearner>(" | "), ControllerFlagKind::kText},
          {"--irl-iterations", "known_b, model_free: iterations per gain request (fixed count)",
           ControllerFlagKind::kInteger},
          {"--irl-tolerance", "IRL-SDRE: iterate to this tolerance (known_b, model_free: instead of a fixed count)",
           ControllerFlagKind::kNumber}};
}

void IrlSdreSpec::ApplyFlags(const ControllerFlagValues& values, int n) {
  const std::string* learner_text = nullptr;
  std::optional<int> iterations;
  std::optional<double> tolerance;
  for (const auto& [flag, text] : values) {
    try {
      if (flag == "--learner") learner_text = &text;
      if (flag == "--irl-iterations") iterations = std::stoi(text);
      if (flag == "--irl-tolerance") tolerance = std::stod(text);
    } catch (const std::logic_error&) {  // the command line checked the kind; out of range is left
      throw std::invalid_argument(flag + ": not a number in range: " + text);
    }
  }
  if (values.empty()) return;
  if (learner_text != nullptr) {
    const auto chosen = EnumFromName<IrlLearner>(*learner_text);
    if (!chosen)
      throw std::invalid_argument("--learner: unknown learner \"" + *learner_text + "\"; known: " + EnumNameList<IrlLearner>());
    learner = *chosen;
  }
  const bool paper = learner == IrlLearner::kPaper;
  if (iterations) {
    if (paper)
      throw std::invalid_argument("--irl-iterations: a fixed count applies to --learner known_b or model_free (the paper's "
                                  "learner iterates to its tolerance)");
    rt.iterations = *iterations;
    rt.tolerance = 0.0;
  }
  if (tolerance) {
    if (iterations) throw std::invalid_argument("--irl-tolerance: give either --irl-iterations or --irl-tolerance");
    if (!(*tolerance > 0.0)) throw std::invalid_argument("--irl-tolerance: must be > 0, got " + std::to_string(*tolerance));
    if (paper) irl.tolerance = *tolerance;
    else rt.tolerance = *tolerance;
  }
  std::string why;
  if (!IsValid(n, &why)) throw std::invalid_argument(values.front().first + ": " + why);
}

IrlOptions IrlSdreSpec::PaperOptions(int n) const {
  IrlOptions o = irl;
  const int n1 = n * (n + 1) / 2;
  if (o.rollouts == 0 && n > 0) o.rollouts = std::max(15, 2 * n1);
  return o;
}

bool IrlSdreSpec::IsValid(int n, std::string* why) const {
  auto fail = [&](const std::string& msg) {
    if (why != nullptr) *why = msg;
    return false;
  };
  if (learner == IrlLearner::kPaper) {
    if (n > 0 && !PaperOptions(n).IsValid(n, why)) return false;
    if (!(max_rollout_samples >= 1.0 && max_rollout_samples <= kMaxMaxRolloutSamples))
      return fail("max_rollout_samples must be in [1, 1e13], got " + std::to_string(max_rollout_samples));
  } else {
    const RealTimeIrlOptions& r = rt;
    if (r.iterations < 1) return fail("iterations must be >= 1, got " + std::to_string(r.iterations));
    if (!(r.tolerance >= 0.0) || !std::isfinite(r.tolerance))
      return fail("tolerance must be >= 0 (0: a fixed number of iterations), got " + std::to_string(r.tolerance));
    if (r.max_iterations < 1) return fail("max_iterations must be >= 1, got " + std::to_string(r.max_iterations));
    if (!(r.window >= 0.0) || !std::isfinite(r.window)) return fail("window must be > 0 (0: automatic), got " + std::to_string(r.window));
    if (r.steps < 0) return fail("steps must be >= 1 (0: automatic), got " + std::to_string(r.steps));
    if (!(r.exploration >= 0.0) || !std::isfinite(r.exploration))
      return fail("exploration must be >= 0, got " + std::to_string(r.exploration));
    const int n1 = n * (n + 1) / 2;
    if (n > 0 && r.rollouts != 0 && r.rollouts < n1)
      return fail("rollouts must be >= n(n+1)/2 = " + std::to_string(n1) + " (0: automatic), got " +
                  std::to_string(r.rollouts));
    // Bounded work per request (as the paper learner's limits): the data are rollouts x steps
    // RK4 steps, the iterations at most max_iterations.
    if (r.rollouts > IrlOptions::kMaxRollouts)
      return fail("rollouts must be at most " + std::to_string(IrlOptions::kMaxRollouts) + ", got " +
                  std::to_string(r.rollouts));
    if (r.steps > 100000) return fail("steps must be at most 100000, got " + std::to_string(r.steps));
    if (static_cast<double>(std::max(r.rollouts, 1)) * std::max(r.steps, 1) > IrlOptions::kMaxDataPoints)
      return fail("rollouts x steps must be at most " + std::to_string(static_cast<long>(IrlOptions::kMaxDataPoints)) +
                  " (the RK4 steps of one request), got " + std::to_string(r.rollouts) + " x " + std::to_string(r.steps));
    if (r.iterations > IrlOptions::kMaxIterations || r.max_iterations > IrlOptions::kMaxIterations)
      return fail("iterations and max_iterations must be at most " + std::to_string(IrlOptions::kMaxIterations));
    if (learner == IrlLearner::kModelFree && r.exploration == 0.0)
      return fail("exploration must be > 0 for learner = \"model_free\" (without it the data cannot determine K)");
  }
  if (n > 0 && initial_gain.size() > 0 && (initial_gain.cols() != n || !initial_gain.allFinite()))
    return fail("initial_gain must be a finite m x " + std::to_string(n) + " matrix, got " +
                std::to_string(initial_gain.rows()) + " x " + std::to_string(initial_gain.cols()));
  if (n > 0 && !initial_poles.empty() && static_cast<int>(initial_poles.size()) != n)
    return fail("initial_poles must have " + std::to_string(n) + " entries, got " +
                std::to_string(initial_poles.size()));
  if (source == IrlDataSourceKind::kEulerLocalModel && irl.quadrature == IrlQuadrature::kSource)
    return fail("quadrature = source needs the rk4 data source");
  return true;
}

namespace {

// What a user whose system the paper's learner fails on should try: the paper's learner was
// tuned on the paper's system (its window, sample time, noise and K0 by placement at every
// request), and nothing else told them.
constexpr const char* kOtherLearner =
    "; the paper's learner was tuned on the paper's system: learner = \"known_b\" (the default of a scenario "
    "table) learns from the same frozen model without exploration, its window scaled to the closed loop";

class IrlSdreController final : public Controller {
 public:
  IrlSdreController(const Model& model, const IrlSdreSpec& spec)
      : spec_(spec),
        solver_(model.num_states, model.num_inputs, spec.PaperOptions(model.num_states)),
        distance_(model.num_states, model.num_inputs) {
    const IrlOptions o = spec.PaperOptions(model.num_states);
    samples_per_iteration_ = static_cast<double>(o.rollouts) * (o.Samples() - 1);
    if (spec_.initial_poles.empty())
      for (int i = 1; i <= model.num_states; ++i) spec_.initial_poles.push_back(-static_cast<double>(i));
  }

  void Compute(double t, const Eigen::Ref<const Eigen::VectorXd>& x, const SdcMatrices& s, GainOutput& out) override {
    out.has_P = false;
    out.request = -1;
    if (!s.AllFinite()) return out.Fail(ModelFault::kNonFinite, "the SDC matrices are not finite", x);
    try {
      detail::CheckCareArguments(s.A, s.B, s.Q, s.R);
    } catch (const std::invalid_argument& e) {
      return out.Fail(ModelFault::kInvalid, e.what(), x);
    }
    // SolveIrl throws on an R that is not positive definite: at a state reached in a simulation
    // that is a numerical outcome, so it is checked here.
    if (Eigen::LLT<Eigen::MatrixXd>(s.R).info() != Eigen::Success)
      return out.Fail(ModelFault::kInvalid, "R(x) must be positive definite, got R = " + detail::Show(s.R), x);
    const PlaceResult k0 = Place(s.A, s.B, spec_.initial_poles);
    if (k0.status != PlaceStatus::kPlaced) return out.Fail(k0.status, k0.message, x);
    if (samples_ >= spec_.max_rollout_samples) {
      std::ostringstream os;
      os << "the learning budget of " << spec_.max_rollout_samples << " rollout samples is spent after " << calls_
         << " requests (max_rollout_samples in [controllers.irl_sdre]; raise it for a longer run)" << kOtherLearner;
      return out.Fail(IrlStatus::kLearningBudget, os.str(), x);
    }
    NormalRng rng(SeedAt(spec_.seed, t, x));
    const IrlResult& irl = spec_.source == IrlDataSourceKind::kEulerLocalModel
                               ? solver_.Solve(s.B, s.Q, s.R, k0.K, EulerLocalModel(s.A, s.B), rng)
                               : solver_.Solve(s.B, s.Q, s.R, k0.K, Rk4LocalModel(s.A, s.B), rng);
    ++calls_;
    iterations_ += irl.iterations;
    samples_ += static_cast<double>(irl.iterations) * samples_per_iteration_;
    min_rank_ = calls_ == 1 ? irl.rank : std::min(min_rank_, irl.rank);
    max_condition_ = std::max(max_condition_, irl.condition_number);
    if (!irl.usable()) return out.Fail(irl.status, irl.message + kOtherLearner, x);
    if (irl.status != IrlStatus::kConverged) {
      ++not_converged_;
      if (warnings_.size() < 5) warnings_.push_back(irl.message + " at x = " + detail::ShowVector(x));
    }
    out.K = irl.K;
    if (want_P_) {
      out.P = irl.P;
      out.has_P = true;
    }
    distance_.Note(s, out);
    out.status = GainStatus::kOk;
  }

  void Commit(const GainOutput& out) override {
    if (out.ok()) distance_.Commit(out);
  }

  bool EnableP() override {
    want_P_ = true;
    return true;
  }

  ControllerReport Report() const override {
    ControllerReport r;
    r.labels.push_back({"learner", "paper"});
    r.values.push_back({"irl_calls", static_cast<double>(calls_), true, false});
    r.values.push_back({"irl_iterations", static_cast<double>(iterations_), true, true});
    r.values.push_back({"irl_rollout_samples", samples_, true, false});
    r.values.push_back({"irl_not_converged", static_cast<double>(not_converged_), true, false});
    r.values.push_back({"irl_min_rank", static_cast<double>(min_rank_), true, false});
    r.values.push_back({"irl_max_condition", max_condition_, false, false});
    r.warnings = warnings_;
    distance_.AddTo(r);
    if (not_converged_ > 0)
      r.warnings.insert(r.warnings.begin(), std::to_string(not_converged_) + " of " + std::to_string(calls_) +
                                                " IRL calls stopped at max_iterations without converging");
    return r;
  }

 private:
  IrlSdreSpec spec_;
  IrlSolver solver_;  // its storage is reused by every request
  detail::GainDistance distance_;
  bool want_P_ = false;
  long calls_ = 0, iterations_ = 0, not_converged_ = 0;
  double samples_ = 0.0, samples_per_iteration_ = 0.0;  // the learning budget's count
  int min_rank_ = 0;
  double max_condition_ = 0.0;
  std::vector<std::string> warnings_;
};

}  // namespace

std::unique_ptr<Controller> MakeController(const IrlSdreSpec& spec, const Model& model) {
  model.Validate();
  std::string why;
  if (!spec.IsValid(model.num_states, &why)) throw std::invalid_argument("irl_sdre controller: " + why);
  if (spec.initial_gain.size() > 0 && spec.initial_gain.rows() != model.num_inputs)
    throw std::invalid_argument("irl_sdre controller: initial_gain must have m = " + std::to_string(model.num_inputs) +
                                " rows, got " + std::to_string(spec.initial_gain.rows()));
  if (spec.learner != IrlLearner::kPaper) return detail::MakeRealTimeIrlController(spec, model);
  return std::make_unique<IrlSdreController>(model, spec);
}

}  // namespace sdre
