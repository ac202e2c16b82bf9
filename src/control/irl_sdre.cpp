#include <sdre/control/irl_sdre.hpp>

#include <sdre/control/data_source.hpp>
#include <sdre/control/random.hpp>
#include <sdre/linalg/place.hpp>

#include <algorithm>
#include <climits>
#include <sstream>
#include <stdexcept>

#include "detail/checks.hpp"

namespace sdre {

IrlSdreSpec IrlSdreSpec::Rk4Variant() {
  IrlSdreSpec s;
  s.source = IrlDataSourceKind::kRk4LocalModel;
  s.irl.quadrature = IrlQuadrature::kSource;
  return s;
}

IrlSdreSpec IrlSdreSpec::Read(const SettingsTable& t, int n) {
  IrlSdreSpec s;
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
  integer("max_iterations", s.irl.max_iterations);
  integer("rollouts", s.irl.rollouts);
  number("sample_time", s.irl.sample_time);
  number("window", s.irl.window);
  number("noise", s.irl.noise);
  number("tolerance", s.irl.tolerance);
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
  std::string why;
  if (!s.irl.IsValid(n, &why)) t.FailOptions(Keys(), why);
  return s;
}

bool IrlSdreSpec::IsValid(int n, std::string* why) const {
  auto fail = [&](const std::string& msg) {
    if (why != nullptr) *why = msg;
    return false;
  };
  if (n > 0 && !irl.IsValid(n, why)) return false;
  if (n > 0 && !initial_poles.empty() && static_cast<int>(initial_poles.size()) != n)
    return fail("initial_poles must have " + std::to_string(n) + " entries, got " +
                std::to_string(initial_poles.size()));
  if (source == IrlDataSourceKind::kEulerLocalModel && irl.quadrature == IrlQuadrature::kSource)
    return fail("quadrature = source needs the rk4 data source");
  return true;
}

namespace {

class IrlSdreController final : public Controller {
 public:
  IrlSdreController(const Model& model, const IrlSdreSpec& spec)
      : spec_(spec), solver_(model.num_states, model.num_inputs, spec.irl) {
    if (spec_.initial_poles.empty())
      for (int i = 1; i <= model.num_states; ++i) spec_.initial_poles.push_back(-static_cast<double>(i));
  }

  void Compute(double t, const Eigen::Ref<const Eigen::VectorXd>& x, const SdcMatrices& s, GainOutput& out) override {
    out.has_P = false;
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
    NormalRng rng(SeedAt(spec_.seed, t, x));
    const IrlResult& irl = spec_.source == IrlDataSourceKind::kEulerLocalModel
                               ? solver_.Solve(s.B, s.Q, s.R, k0.K, EulerLocalModel(s.A, s.B), rng)
                               : solver_.Solve(s.B, s.Q, s.R, k0.K, Rk4LocalModel(s.A, s.B), rng);
    ++calls_;
    iterations_ += irl.iterations;
    min_rank_ = calls_ == 1 ? irl.rank : std::min(min_rank_, irl.rank);
    max_condition_ = std::max(max_condition_, irl.condition_number);
    if (!irl.usable()) return out.Fail(irl.status, irl.message, x);
    if (irl.status != IrlStatus::kConverged) {
      ++not_converged_;
      if (warnings_.size() < 5) warnings_.push_back(irl.message + " at x = " + detail::ShowVector(x));
    }
    out.K = irl.K;
    if (want_P_) {
      out.P = irl.P;
      out.has_P = true;
    }
    out.status = GainStatus::kOk;
  }

  bool EnableP() override {
    want_P_ = true;
    return true;
  }

  ControllerReport Report() const override {
    ControllerReport r;
    r.values.push_back({"irl_calls", static_cast<double>(calls_), true, false});
    r.values.push_back({"irl_iterations", static_cast<double>(iterations_), true, true});
    r.values.push_back({"irl_not_converged", static_cast<double>(not_converged_), true, false});
    r.values.push_back({"irl_min_rank", static_cast<double>(min_rank_), true, false});
    r.values.push_back({"irl_max_condition", max_condition_, false, false});
    r.warnings = warnings_;
    if (not_converged_ > 0)
      r.warnings.insert(r.warnings.begin(), std::to_string(not_converged_) + " of " + std::to_string(calls_) +
                                                " IRL calls stopped at max_iterations without converging");
    return r;
  }

 private:
  IrlSdreSpec spec_;
  IrlSolver solver_;  // its storage is reused by every request
  bool want_P_ = false;
  long calls_ = 0, iterations_ = 0, not_converged_ = 0;
  int min_rank_ = 0;
  double max_condition_ = 0.0;
  std::vector<std::string> warnings_;
};

}  // namespace

std::unique_ptr<Controller> MakeController(const IrlSdreSpec& spec, const Model& model) {
  model.Validate();
  std::string why;
  if (!spec.IsValid(model.num_states, &why)) throw std::invalid_argument("irl_sdre controller: " + why);
  return std::make_unique<IrlSdreController>(model, spec);
}

}  // namespace sdre
