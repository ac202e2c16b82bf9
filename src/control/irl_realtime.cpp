#include "control/irl_realtime.hpp"

#include <sdre/control/interval_data.hpp>
#include <sdre/control/learning.hpp>
#include <sdre/linalg/place.hpp>

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "detail/checks.hpp"

namespace sdre::detail {

double GainDistance::At(const SdcMatrices& s, const Eigen::MatrixXd& K) {
  const CareResult& r = care_.Solve(s.A, s.B, s.Q, s.R);
  if (!r.ok()) return std::numeric_limits<double>::quiet_NaN();
  const double scale = r.K.norm();
  return scale > 0.0 ? (K - r.K).norm() / scale : (K - r.K).norm();
}

void GainDistance::Commit(double d) {
  if (!std::isfinite(d)) return;
  max_ = std::max(max_, d);
  sum_ += d;
  ++count_;
}

void GainDistance::AddTo(ControllerReport& report) const {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  report.values.push_back({"gain_error_max", count_ > 0 ? max_ : nan, false, true, true});
  report.values.push_back({"gain_error_mean", count_ > 0 ? sum_ / static_cast<double>(count_) : nan, false, false, true});
}

namespace {

// The known_b request of Algorithm RT for a fixed (N, M): the same data (RK4 on the frozen
// closed loop with the integrals as states, one window per rollout start) and the same
// iteration and stopping rules as LinearDataSource + KnownBLearner, in fixed-size storage
// (no allocation, everything inlined). The rows are square (N1 rollouts for N1 unknowns), so the
// least squares are LU solves with partial pivoting; the rank test and the condition reported
// use max |u_ii| / min |u_ii| of the LU of the equilibrated vech S (a lower bound of its
// condition number) against 1e10.
template <int N, int M>
class FastKnownB final : public FastLearner {
  static constexpr int N1 = N * (N + 1) / 2;
  using MatN = Eigen::Matrix<double, N, N>;
  using MatB = Eigen::Matrix<double, N, M>;
  using MatK = Eigen::Matrix<double, M, N>;
  using MatM = Eigen::Matrix<double, M, M>;
  using VecN = Eigen::Matrix<double, N, 1>;
  using Square = Eigen::Matrix<double, N1, N1>;
  using VecL = Eigen::Matrix<double, N1, 1>;

 public:
  FastKnownB(const Eigen::MatrixXd& starts, const DataOptions& data, const LearnOptions& warm, const LearnOptions& cold)
      : starts_(starts), window_(data.window), steps_(data.steps), warm_(warm), cold_(cold) {
    result_.P = Eigen::MatrixXd::Zero(N, N);
    result_.K = Eigen::MatrixXd::Zero(M, N);
    result_.unknowns = N1;
    result_.history.reserve(64);
  }

  const LearnResult* Learn(const SdcMatrices& s, const Eigen::MatrixXd& K0_in, bool cold) override {
    const MatN A = s.A, Q = s.Q;
    const MatB B = s.B;
    const MatM R = s.R;
    const MatK K0 = K0_in;
    const MatN Acl = A - B * K0;
    // Data: x' = (A - B K0) x, S' = vech(x x'), W' = x u' with u = -K0 x.
    const double h = window_ / steps_;
    for (int r = 0; r < N1; ++r) {
      VecN x = starts_.col(r);
      x0_.col(r) = x;
      VecL S = VecL::Zero();
      MatB W = MatB::Zero();
      for (int k = 0; k < steps_; ++k) {
        const VecN k1 = Acl * x;
        const VecN x2 = x + (0.5 * h) * k1;
        const VecN k2 = Acl * x2;
        const VecN x3 = x + (0.5 * h) * k2;
        const VecN k3 = Acl * x3;
        const VecN x4 = x + h * k3;
        const VecN k4 = Acl * x4;
        Accumulate(x, K0, h / 6.0, S, W);
        Accumulate(x2, K0, h / 3.0, S, W);
        Accumulate(x3, K0, h / 3.0, S, W);
        Accumulate(x4, K0, h / 6.0, S, W);
        x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
      }
      if (!x.allFinite() || !S.allFinite() || !W.allFinite()) return nullptr;
      x1_.col(r) = x;
      S_.col(r) = S;
      W_[r] = W;
    }
    result_.history.clear();
    result_.message.clear();
    result_.iterations = 0;
    // The rank test on vech S.
    Square M0 = S_.transpose();
    Equilibrate(M0);
    lu_.compute(M0);
    // max |u_ii| / min |u_ii| of the LU: a lower bound of the condition number, cheap
    const auto u = lu_.matrixLU().diagonal().cwiseAbs();
    const double u_min = u.minCoeff();
    result_.condition = u_min > 0.0 ? u.maxCoeff() / u_min : std::numeric_limits<double>::infinity();
    result_.rank = result_.condition < 1e10 ? N1 : N1 - 1;  // at least one dependent direction
    if (result_.rank < N1) {
      result_.status = LearnStatus::kRankDeficient;
      result_.message = "rank_deficient: the rollouts' data matrix has rank " + std::to_string(result_.rank) + " of " +
                        std::to_string(N1);
      return &result_;
    }
    const LearnOptions& o = cold ? cold_ : warm_;
    const Eigen::Matrix<double, M, N> RinvBt = R.llt().solve(B.transpose());
    MatK Kk = K0, Knext;
    MatN P;
    const int cap = o.iterations > 0 ? o.iterations : o.max_iterations;
    double previous = std::numeric_limits<double>::infinity();
    for (int k = 0; k < cap; ++k) {
      const MatN Qk = Q + Kk.transpose() * R * Kk;
      Square theta;
      VecL xi;
      for (int i = 0; i < N1; ++i) {
        MatN Si;
        for (int a = 0; a < N; ++a)
          for (int b = a; b < N; ++b) Si(a, b) = Si(b, a) = S_(VechIndex(N, a, b), i);
        const MatN G = B * (Kk * Si + W_[i].transpose());
        double trace = 0.0;
        for (int a = 0; a < N; ++a) {
          theta(i, VechIndex(N, a, a)) = Delta(i, a, a) - 2.0 * G(a, a);
          trace += Qk(a, a) * Si(a, a);
          for (int b = a + 1; b < N; ++b) {
            theta(i, VechIndex(N, a, b)) = 2.0 * Delta(i, a, b) - 2.0 * (G(a, b) + G(b, a));
            trace += 2.0 * Qk(a, b) * Si(a, b);
          }
        }
        xi(i) = -trace;
      }
      for (int i = 0; i < N1; ++i) {  // rows normalized, then columns equilibrated (as SolveLs)
        const double rn = theta.row(i).norm();
        if (rn > 0.0 && std::isfinite(rn)) {
          theta.row(i) /= rn;
          xi(i) /= rn;
        }
      }
      const VecL scale = Equilibrate(theta);
      lu_.compute(theta);
      const VecL sol = (lu_.solve(xi).array() / scale.array()).matrix();
      for (int a = 0; a < N; ++a)
        for (int b = a; b < N; ++b) P(a, b) = P(b, a) = sol(VechIndex(N, a, b));
      Knext = RinvBt * P;
      result_.iterations = k + 1;
      if (!P.allFinite() || !Knext.allFinite()) {
        result_.status = LearnStatus::kNonFinite;
        result_.message = "iteration " + std::to_string(k) + ": the learned P or K is not finite";
        return &result_;
      }
      result_.P = P;
      result_.K = Knext;
      if (Eigen::LLT<MatN>(P).info() != Eigen::Success) {
        result_.status = LearnStatus::kNotPositiveDefinite;
        result_.message = "iteration " + std::to_string(k) + ": the learned P is not positive definite";
        return &result_;
      }
      const double change = (Knext - Kk).norm();
      const double sc = std::max(1.0, Knext.norm());
      result_.history.push_back({k, change, 0.0});
      LearnStatus end = LearnStatus::kNotRun;
      if (change <= o.tolerance * sc)
        end = LearnStatus::kConverged;
      else if (k >= 1 && change <= o.stall * sc && change > 0.5 * previous)
        end = LearnStatus::kStalled;
      else if (o.iterations > 0 && k + 1 == o.iterations)
        end = LearnStatus::kCompleted;
      if (end != LearnStatus::kNotRun) {
        result_.status = end;
        return &result_;
      }
      previous = change;
      Kk = Knext;
    }
    result_.status = LearnStatus::kMaxIterations;
    result_.message = "reached max_iterations = " + std::to_string(cap);
    return &result_;
  }

 private:
  // integral += w [vech(x x'), x (-K0 x)']
  static void Accumulate(const VecN& x, const MatK& K0, double w, VecL& S, MatB& W) {
    for (int a = 0; a < N; ++a)
      for (int b = a; b < N; ++b) S(VechIndex(N, a, b)) += w * x(a) * x(b);
    const Eigen::Matrix<double, M, 1> u = -K0 * x;
    W.noalias() += (w * x) * u.transpose();
  }
  // x1[a] x1[b] - x0[a] x0[b] without the cancellation of the products (as the learners do)
  double Delta(int i, int a, int b) const {
    const double x0a = x0_(a, i), x0b = x0_(b, i);
    const double da = x1_(a, i) - x0a, db = x1_(b, i) - x0b;
    return x0a * db + da * x0b + da * db;
  }
  static VecL Equilibrate(Square& mat) {
    VecL scale;
    for (int j = 0; j < N1; ++j) {
      const double c = mat.col(j).norm();
      scale(j) = c > 0.0 ? c : 1.0;
      mat.col(j) /= scale(j);
    }
    return scale;
  }

  Eigen::Matrix<double, N, N1> starts_;
  double window_;
  int steps_;
  LearnOptions warm_, cold_;
  Eigen::Matrix<double, N, N1> x0_, x1_;
  Eigen::Matrix<double, N1, N1> S_;
  std::array<MatB, N1> W_;
  Eigen::PartialPivLU<Square> lu_;
  LearnResult result_;
};

std::unique_ptr<FastLearner> MakeFastKnownB(Eigen::Index n, Eigen::Index m, const Eigen::MatrixXd& starts,
                                            const DataOptions& data, const LearnOptions& warm, const LearnOptions& cold) {
  if (starts.cols() != n * (n + 1) / 2) return nullptr;
  if (n == 2 && m == 1) return std::make_unique<FastKnownB<2, 1>>(starts, data, warm, cold);
  if (n == 3 && m == 1) return std::make_unique<FastKnownB<3, 1>>(starts, data, warm, cold);
  if (n == 4 && m == 1) return std::make_unique<FastKnownB<4, 1>>(starts, data, warm, cold);
  if (n == 4 && m == 2) return std::make_unique<FastKnownB<4, 2>>(starts, data, warm, cold);
  return nullptr;
}

// Algorithm RT (docs/learning.md): data of the frozen model once per request, then a few
// off-policy iterations from the last committed gain.
class RealTimeIrlController final : public Controller {
 public:
  RealTimeIrlController(const Model& model, const IrlSdreSpec& spec, bool fixed_size)
      : spec_(spec),
        n_(model.num_states),
        m_(model.num_inputs),
        model_free_(spec.learner == IrlLearner::kModelFree),
        source_(Eigen::MatrixXd::Zero(n_, n_), Eigen::MatrixXd::Zero(n_, m_)),
        warm_(n_, m_, WarmOptions(spec.rt)),
        cold_(n_, m_, ColdOptions(spec.rt)),
        warm_free_(n_, m_, WarmOptions(spec.rt)),
        cold_free_(n_, m_, ColdOptions(spec.rt)),
        distance_(n_, m_) {
    if (spec_.initial_poles.empty())
      for (int i = 1; i <= n_; ++i) spec_.initial_poles.push_back(-static_cast<double>(i));
    const int n1 = n_ * (n_ + 1) / 2;
    const int rollouts = spec.rt.rollouts > 0 ? spec.rt.rollouts : n1 + (model_free_ ? n_ * m_ : 0);
    starts_ = RolloutStarts(n_, rollouts);
    data_options_.window = spec.rt.window > 0.0 ? spec.rt.window : (model_free_ ? 0.02 : 0.01);
    data_options_.steps = spec.rt.steps > 0 ? spec.rt.steps : (model_free_ ? 4 : 2);
    if (model_free_)
      exploration_ = Exploration::SumOfSinusoids(m_, spec.rt.exploration, spec.rt.frequencies, spec.rt.max_frequency,
                                                 spec.seed);
    else if (fixed_size)
      fast_ = MakeFastKnownB(n_, m_, starts_, data_options_, WarmOptions(spec.rt), ColdOptions(spec.rt));
  }

  void Compute(double t, const Eigen::Ref<const Eigen::VectorXd>& x, const SdcMatrices& s, GainOutput& out) override {
    (void)t;
    out.has_P = false;
    out.reference_distance = std::numeric_limits<double>::quiet_NaN();
    if (!s.AllFinite()) return out.Fail(ModelFault::kNonFinite, "the SDC matrices are not finite", x);
    try {
      CheckCareArguments(s.A, s.B, s.Q, s.R);
    } catch (const std::invalid_argument& e) {
      return out.Fail(ModelFault::kInvalid, e.what(), x);
    }
    if (Eigen::LLT<Eigen::MatrixXd>(s.R).info() != Eigen::Success)
      return out.Fail(ModelFault::kInvalid, "R(x) must be positive definite, got R = " + Show(s.R), x);
    ++calls_;
    // The frozen model is the experiment; the learner sees only its interval data.
    source_.SetModel(s.A, s.B);
    const LearnResult* r = nullptr;
    if (has_committed_) {
      r = Learn(s, committed_K_, false);
      if (r != nullptr && !r->usable()) {
        ++restarts_;
        if (warnings_.size() < 5)
          warnings_.push_back("the warm gain failed (" + r->message + ") at x = " + ShowVector(x) + "; restarted from " +
                              (spec_.initial_gain.size() > 0 ? "initial_gain" : "pole placement"));
        r = nullptr;
      }
    }
    if (r == nullptr) {
      ++cold_starts_;
      if (spec_.initial_gain.size() > 0) {
        r = Learn(s, spec_.initial_gain, true);
      } else {
        const PlaceResult k0 = Place(s.A, s.B, spec_.initial_poles);
        if (k0.status != PlaceStatus::kPlaced) return out.Fail(k0.status, k0.message, x);
        r = Learn(s, k0.K, true);
      }
      if (r == nullptr) return out.Fail(LearnStatus::kNonFinite, "the frozen model's rollouts are not finite", x);
    }
    iterations_ += r->iterations;
    max_condition_ = std::max(max_condition_, r->condition);
    if (!r->usable()) return out.Fail(r->status, r->message, x);
    if (r->status == LearnStatus::kStalled) ++stalled_;
    out.K = r->K;
    if (want_P_) {
      out.P = r->P;
      out.has_P = true;
    }
    out.reference_distance = distance_.At(s, out.K);
    out.status = GainStatus::kOk;
  }

  void Commit(const GainOutput& out) override {
    if (!out.ok()) return;
    committed_K_ = out.K;
    has_committed_ = true;
    distance_.Commit(out.reference_distance);
  }

  bool EnableP() override {
    want_P_ = true;
    return true;
  }

  ControllerReport Report() const override {
    ControllerReport r;
    r.labels.push_back({"learner", std::string(NameOf(spec_.learner))});
    r.values.push_back({"irl_calls", static_cast<double>(calls_), true, false});
    r.values.push_back({"irl_iterations", static_cast<double>(iterations_), true, true});
    r.values.push_back({"irl_cold_starts", static_cast<double>(cold_starts_), true, false});
    r.values.push_back({"irl_restarts", static_cast<double>(restarts_), true, false});
    r.values.push_back({"irl_stalled", static_cast<double>(stalled_), true, false});
    r.values.push_back({"irl_max_condition", max_condition_, false, false});
    distance_.AddTo(r);
    r.warnings = warnings_;
    if (restarts_ > 0)
      r.warnings.insert(r.warnings.begin(), std::to_string(restarts_) + " of " + std::to_string(calls_) +
                                                " requests restarted from the first gain after the warm gain failed");
    return r;
  }

 private:
  static LearnOptions WarmOptions(const RealTimeIrlOptions& rt) {
    LearnOptions o;
    if (rt.tolerance > 0.0) {
      o.tolerance = rt.tolerance;
      o.max_iterations = rt.max_iterations;
    } else {
      o.iterations = rt.iterations;
      o.tolerance = 0.0;  // exactly `iterations`
    }
    o.condition_per_iteration = false;
    return o;
  }
  static LearnOptions ColdOptions(const RealTimeIrlOptions& rt) {
    LearnOptions o;  // to convergence (tol 1e-12) or the data's floor
    o.max_iterations = std::max(rt.max_iterations, 8);
    o.condition_per_iteration = false;
    return o;
  }

  // Data from the frozen model under K0 (plus exploration for model_free), then the learner.
  // Null when the rollouts are not finite.
  const LearnResult* Learn(const SdcMatrices& s, const Eigen::MatrixXd& K0, bool cold) {
    if (fast_) return fast_->Learn(s, K0, cold);
    if (!source_.Rollouts(K0, starts_, exploration_, data_options_, data_)) return nullptr;
    if (model_free_) return &(cold ? cold_free_ : warm_free_).Learn(data_, s.Q, s.R, K0);
    return &(cold ? cold_ : warm_).Learn(data_, s.B, s.Q, s.R, K0);
  }

  IrlSdreSpec spec_;
  int n_, m_;
  bool model_free_;
  LinearDataSource source_;
  KnownBLearner warm_, cold_;
  ModelFreeLearner warm_free_, cold_free_;
  GainDistance distance_;
  std::unique_ptr<FastLearner> fast_;  // the fixed-size known_b path, for the sizes it is made for
  Eigen::MatrixXd starts_;
  DataOptions data_options_;
  Exploration exploration_;
  IntervalData data_;
  Eigen::MatrixXd committed_K_;
  bool has_committed_ = false;
  bool want_P_ = false;
  long calls_ = 0, iterations_ = 0, cold_starts_ = 0, restarts_ = 0, stalled_ = 0;
  double max_condition_ = 0.0;
  std::vector<std::string> warnings_;
};

}  // namespace

std::unique_ptr<Controller> MakeRealTimeIrlController(const IrlSdreSpec& spec, const Model& model, bool fixed_size) {
  return std::make_unique<RealTimeIrlController>(model, spec, fixed_size);
}

}  // namespace sdre::detail
