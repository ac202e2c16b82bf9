#include <sdre/control/irl_sdre.hpp>

#include <sdre/control/controller_option_keys.hpp>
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

std::string Join(const std::vector<std::string>& words, const char* separator = ", ") {
  std::string out;
  for (const std::string& w : words) out += (out.empty() ? "" : separator) + w;
  return out;
}

using Key = OptionKey<IrlSdreSpec>;

// The names of the keys that apply to one kind of learner only: every declaration of the name
// applies to `one` and none to `other`.
std::vector<std::string> KeysOfOnly(const IrlSdreSpec& one, const IrlSdreSpec& other) {
  std::vector<std::string> out;
  for (const std::string& name : OptionNames(IrlSdreSpecKeys())) {
    bool only = true;
    for (const Key& k : IrlSdreSpecKeys())
      if (k.name == name) only = only && k.reported != nullptr && k.reported(one) && !k.reported(other);
    if (only) out.push_back(name);
  }
  return out;
}

const IrlSdreSpec& PaperLearner() {
  static const IrlSdreSpec s;
  return s;
}

const Key& KeyNamed(std::string_view name) {
  for (const Key& k : IrlSdreSpecKeys())
    if (k.name == name) return k;
  throw std::logic_error("IrlSdreSpecKeys has no key " + std::string(name));
}

// The declaration of the key with this flag that applies to the spec, or null.
const Key* KeyOfFlag(std::string_view flag, const IrlSdreSpec& s) {
  for (const Key& k : IrlSdreSpecKeys())
    if (k.flag == flag && (k.reported == nullptr || k.reported(s))) return &k;
  return nullptr;
}

// The learner a table asks for: its `learner`, else the paper's when it sets a key of the
// paper's learner alone, else the scenario default.
IrlLearner LearnerOf(const SettingsTable& t) {
  if (t.Has("learner")) {
    IrlSdreSpec probe;
    const Key& key = KeyNamed("learner");
    if (const std::optional<OptionError> e = key.set(probe, ReadSetting(t, key))) t.FailOption(*e);
    return probe.learner;
  }
  for (const std::string& key : IrlSdreSpec::PaperOnlyKeys())
    if (t.Has(key)) return IrlLearner::kPaper;
  return IrlSdreSpec::ScenarioDefaults().learner;
}

// Keys of one kind of learner only: named when given to the other (only with an explicit
// learner: a paper-only key without one asks for the paper's learner).
void CheckLearnerKeys(const SettingsTable& t, const IrlSdreSpec& s) {
  const bool paper = s.learner == IrlLearner::kPaper;
  for (const std::string& key : IrlSdreSpec::PaperOnlyKeys())
    if (!paper && t.Has(key))
      t.Fail(key, std::string("is a setting of learner = \"paper\" only (this is \"") + NameOf(s.learner).data() + "\")");
  for (const std::string& key : KeysOfOnly(IrlSdreSpec::ScenarioDefaults(), PaperLearner()))
    if (paper && t.Has(key))
      t.Fail(key, std::string("is a setting of the learners \"known_b\" and \"model_free\" (the paper's learner iterates to "
                              "its tolerance; see max_iterations)") +
                      (t.Has("learner") ? "" : "; this table asks for the paper's learner by setting one of " +
                                                   Join(IrlSdreSpec::PaperOnlyKeys())));
}

// initial_poles and initial_gain: their shapes need n.
void ReadInitialGain(const SettingsTable& t, int n, IrlSdreSpec& s) {
  if (t.Has("initial_poles")) {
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
}

}  // namespace

std::vector<std::string> IrlSdreSpec::Keys() { return OptionNames(IrlSdreSpecKeys()); }

std::vector<std::string> IrlSdreSpec::PaperOnlyKeys() { return KeysOfOnly(PaperLearner(), ScenarioDefaults()); }

IrlSdreSpec IrlSdreSpec::Read(const SettingsTable& t, int n) {
  IrlSdreSpec s;
  s.learner = LearnerOf(t);
  CheckLearnerKeys(t, s);
  ReadOptionKeys(t, IrlSdreSpecKeys(), s);
  ReadInitialGain(t, n, s);
  if (const std::optional<OptionError> e = CheckIrlSdreSpec(s, n)) t.FailOption(*e);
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
  std::vector<ControllerFlag> flags;
  for (const Key& k : IrlSdreSpecKeys()) {
    if (k.flag.empty()) continue;
    const std::string part = (k.reported == nullptr ? std::string() : k.reported(PaperLearner()) ? "paper: " : "known_b, model_free: ") +
                             std::string(k.doc) + " (" + std::string(k.range) + ")";
    auto same = std::find_if(flags.begin(), flags.end(), [&](const ControllerFlag& f) { return f.name == k.flag; });
    if (same != flags.end()) {
      same->help += "; " + part;
      continue;
    }
    const ControllerFlagKind kind = k.type == OptionType::kInteger  ? ControllerFlagKind::kInteger
                                    : k.type == OptionType::kNumber ? ControllerFlagKind::kNumber
                                                                    : ControllerFlagKind::kText;
    flags.push_back({std::string(k.flag), "IRL-SDRE " + part, kind});
  }
  return flags;
}

namespace {

// The flag to name for an option error: the flag of the key at fault when it was given, else the
// first flag given (the flags made the spec the check refused).
std::string FlagOf(const OptionError& e, const IrlSdreSpec& s, const ControllerFlagValues& values) {
  for (const auto& [flag, text] : values)
    if (const Key* k = KeyOfFlag(flag, s); k != nullptr && k->name == e.key) return flag;
  return values.front().first;
}

void SetByFlag(IrlSdreSpec& s, const char* flag, const OptionValue& value) {
  const Key* k = KeyOfFlag(flag, s);
  if (k == nullptr) throw std::logic_error(std::string("IrlSdreSpecKeys has no key for ") + flag);
  if (const std::optional<OptionError> e = k->set(s, value)) throw std::invalid_argument(std::string(flag) + ": " + e->Message());
}

}  // namespace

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
  if (learner_text != nullptr) SetByFlag(*this, "--learner", *learner_text);
  const bool paper = learner == IrlLearner::kPaper;
  if (iterations) {
    if (paper)
      throw std::invalid_argument("--irl-iterations: a fixed count applies to --learner known_b or model_free (the paper's "
                                  "learner iterates to its tolerance)");
    SetByFlag(*this, "--irl-iterations", static_cast<long long>(*iterations));
    rt.tolerance = 0.0;
  }
  if (tolerance) {
    if (iterations) throw std::invalid_argument("--irl-tolerance: give either --irl-iterations or --irl-tolerance");
    if (!(*tolerance > 0.0)) throw std::invalid_argument("--irl-tolerance: must be > 0, got " + ShowOptionNumber(*tolerance));
    SetByFlag(*this, "--irl-tolerance", *tolerance);
  }
  if (const std::optional<OptionError> e = CheckIrlSdreSpec(*this, n))
    throw std::invalid_argument(FlagOf(*e, *this, values) + ": " + e->Message());
}

IrlOptions IrlSdreSpec::PaperOptions(int n) const {
  IrlOptions o = irl;
  const int n1 = n * (n + 1) / 2;
  if (o.rollouts == 0 && n > 0) o.rollouts = std::max(15, 2 * n1);
  return o;
}

bool IrlSdreSpec::IsValid(int n, std::string* why) const {
  const std::optional<OptionError> e = CheckIrlSdreSpec(*this, n);
  if (e && why != nullptr) *why = e->Message();
  return !e;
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
