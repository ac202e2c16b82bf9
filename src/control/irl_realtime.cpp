#include "control/irl_realtime.hpp"

#include <sdre/control/interval_data.hpp>
#include <sdre/control/learning.hpp>
#include <sdre/linalg/place.hpp>

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "control/learn_outcome.hpp"
#include "detail/checks.hpp"

namespace sdre::detail {

namespace {
// dst = src for matrices that are almost always of the same size (inlined; resized only on a change)
void CopyInto(const Eigen::MatrixXd& src, Eigen::MatrixXd& dst) {
  if (dst.rows() != src.rows() || dst.cols() != src.cols()) dst.resize(src.rows(), src.cols());
  std::copy_n(src.data(), src.size(), dst.data());
}
}  // namespace

void GainDistance::Note(const SdcMatrices& s, GainOutput& out) {
  Kept& k = kept_[static_cast<std::size_t>(requests_ % static_cast<long>(kept_.size()))];
  k.request = requests_;  // the number NextRequest() gives below
  CopyInto(s.A, k.A);
  CopyInto(s.B, k.B);
  CopyInto(s.Q, k.Q);
  CopyInto(s.R, k.R);
  out.request = NextRequest();
}

void GainDistance::Commit(const GainOutput& out) {
  const Kept& k = kept_[static_cast<std::size_t>(std::max(0L, out.request) % static_cast<long>(kept_.size()))];
  if (out.request < 0 || k.request != out.request) {
    ++unmeasured_;
    return;
  }
  Measure(k.A, k.B, k.Q, k.R, out.K);
}

void GainDistance::Measure(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                           const Eigen::MatrixXd& R, const Eigen::MatrixXd& K) {
  const CareResult& r = care_.Solve(A, B, Q, R);
  if (!r.ok()) {
    ++unmeasured_;
    return;
  }
  const double scale = r.K.norm();
  const double d = scale > 0.0 ? (K - r.K).norm() / scale : (K - r.K).norm();
  if (!std::isfinite(d)) {
    ++unmeasured_;
    return;
  }
  max_ = std::max(max_, d);
  sum_ += d;
  ++count_;
}

void GainDistance::AddTo(ControllerReport& report) const {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  report.values.push_back({"gain_error_max", count_ > 0 ? max_ : nan, false, true, true});
  report.values.push_back({"gain_error_mean", count_ > 0 ? sum_ / static_cast<double>(count_) : nan, false, false, true});
  if (unmeasured_ > 0)
    report.warnings.push_back("gain_error: " + std::to_string(unmeasured_) + " of " + std::to_string(unmeasured_ + count_) +
                              " committed points not measured (the CARE has no stabilizing solution there)");
}

namespace {

// The known_b request of Algorithm RT for a fixed (N, M): the same data (RK4 on the frozen
// closed loop, one window per rollout start) as LinearDataSource, and the policy-iteration core
// of KnownBLearner (detail::PolicyIterate: the same stopping rule, rank test, definiteness check
// and outcome words) at the fixed sizes (N, M), with LeastSquares<N1, N1> instantiated in
// policy_iteration.cpp. No allocation on a usable request.
//
// What this path builds differently, and why it is the same algorithm (docs/learning.md):
// - The behaviour policy is u = -K0 x without exploration (Algorithm KB needs none), so the
//   input integral is W = int x u' = -S K0' for the same quadrature weights: it is formed from S
//   and K0 instead of being accumulated, and the row of iteration k is D - 2 sym(L S) with
//   L = B (K_k - K0) (Regression).
// - The RK4 stages of the linear model are fixed matrices applied to the step's start
//   (CollectData), formed once per request.
// - The rows are square (N1 rollouts for N1 unknowns): the least squares are the core's
//   Gaussian elimination with partial pivoting (LsMethod::kSquareLu), whose pivots give the
//   rank (rank_tolerance, as every learner) and the condition figure (max |u_ii| / min |u_ii|, a
//   lower bound of the condition number; reported for the first iteration). Each rollout's data
//   are scaled once by a power of two, which normalizes its row in every iteration.
template <int N, int M>
class FastKnownB final : public FastLearner {
  static constexpr int N1 = N * (N + 1) / 2;
  using MatN = Eigen::Matrix<double, N, N>;
  using MatB = Eigen::Matrix<double, N, M>;
  using MatK = Eigen::Matrix<double, M, N>;
  using MatM = Eigen::Matrix<double, M, M>;
  using States = Eigen::Matrix<double, N1, N>;  // row r: the state of rollout r
  using Square = Eigen::Matrix<double, N1, N1>;  // row r: rollout r; column v: vech index
  using VecL = Eigen::Matrix<double, N1, 1>;

  // vech position of (a, b) in either order
  static constexpr int V(int a, int b) { return static_cast<int>(a <= b ? VechIndex(N, a, b) : VechIndex(N, b, a)); }

 public:
  // automatic: the window of each request is rule.WindowFor(A - B K0), else data.window.
  FastKnownB(const Eigen::MatrixXd& starts, const DataOptions& data, bool automatic, const DataWindowRule& rule,
             const LearnOptions& warm, const LearnOptions& cold)
      : starts_(starts.transpose()),
        window_(data.window),
        automatic_(automatic),
        rule_(rule),
        steps_(data.steps),
        warm_(warm),
        cold_(cold) {
    result_.P = Eigen::MatrixXd::Zero(N, N);
    result_.K = Eigen::MatrixXd::Zero(M, N);
    result_.unknowns = N1;
    result_.history.reserve(64);
  }

  bool Load(const SdcMatrices& s) override {
    if (s.A.rows() != N || s.A.cols() != N || s.B.rows() != N || s.B.cols() != M || s.Q.rows() != N ||
        s.Q.cols() != N || s.R.rows() != M || s.R.cols() != M)
      return false;
    A_ = s.A;
    B_ = s.B;
    Q_ = s.Q;
    R_ = s.R;
    if (!A_.allFinite() || !B_.allFinite() || !Q_.allFinite() || !R_.allFinite()) return false;
    if (!Symmetric(Q_) || !Symmetric(R_)) return false;
    if constexpr (M == 1) return R_(0, 0) > 0.0;
    else return Eigen::LLT<MatM>(R_).info() == Eigen::Success;
  }

  void Keep(long request) override {
    KeptMatrices& k = kept_[static_cast<std::size_t>(request % static_cast<long>(kept_.size()))];
    k.request = request;
    k.A = A_;
    k.B = B_;
    k.Q = Q_;
    k.R = R_;
  }
  bool Kept(long request, Eigen::MatrixXd& A, Eigen::MatrixXd& B, Eigen::MatrixXd& Q,
            Eigen::MatrixXd& R) const override {
    if (request < 0) return false;
    const KeptMatrices& k = kept_[static_cast<std::size_t>(request % static_cast<long>(kept_.size()))];
    if (k.request != request) return false;
    A = k.A;
    B = k.B;
    Q = k.Q;
    R = k.R;
    return true;
  }

  const LearnResult* Learn(const Eigen::MatrixXd& K0_in, bool cold) override {
    const MatK K0 = K0_in;
    const MatN Acl = A_ - B_ * K0;
    if (!CollectData(Acl, automatic_ ? rule_.WindowFor(Acl) : window_)) return nullptr;
    result_.history.clear();
    result_.message.clear();
    const LearnOptions& o = cold ? cold_ : warm_;
    Iteration it(*this, K0, o.rank_tolerance);
    PiTrace trace;
    const PiEnd end = PolicyIterate(RuleOf(o), Definiteness::kChecked, it, trace);
    if (it.improved) {  // the last finite P and K (a failed request keeps the previous ones)
      result_.P = it.P_out;
      result_.K = it.K_out;
    }
    SetLearnOutcome(end, trace, Explain::kFailuresOnly, o, result_);
    return &result_;
  }

 private:
  // One request's iteration: the Problem of PolicyIterate (policy_iteration.hpp). Its state is
  // a local of Learn, not the learner's members: as members, every store of the iteration went
  // to memory (the history's push_back, a call, could have read them), which cost the known_b
  // paper row about a fifth.
  struct Iteration {
    Iteration(FastKnownB& learner, const MatK& k0, double rank_tolerance)
        : l(learner), K0(k0), Kk(k0), tolerance(rank_tolerance) {
      if constexpr (M == 1) RinvBt = l.B_.transpose() / l.R_(0, 0);  // R^-1 B' (R is positive definite: Load)
      else RinvBt = l.R_.llt().solve(l.B_.transpose());
    }
    int Unknowns() const { return N1; }
    const MatN& P() const { return Pk; }
    double Change() const { return (Knext - Kk).norm(); }
    const MatK& Next() const { return Knext; }
    void Record(int k, double change, const RankReport& ls) { l.result_.history.push_back({k, change, ls.condition}); }
    void Advance() { Kk = Knext; }
    // The rows come normalized (CollectData scales each rollout's data, which scales its row in
    // every iteration); the columns are scaled by powers of two, which changes neither the
    // pivots chosen nor the solution's bits, only the pivots' ratio: the condition figure of
    // the first iteration, whose matrix is D (Kk = K0 there, L = 0): D_r = Acl S_r + S_r Acl'
    // (x' = Acl x) is vech S under a map that is invertible when Acl is Hurwitz, so its rank is
    // the data's.
    PiEnd Evaluate(int k, RankReport& ls) {
      if (k == 0) {  // Kk = K0: L = 0 and the matrix is D
        theta = l.D_;
        l.Weights(l.Q_ + K0.transpose() * l.R_ * K0, xi);
      } else {
        l.Regression(l.Q_ + Kk.transpose() * l.R_ * Kk, l.B_ * (Kk - K0), theta, xi);
      }
      ls = l.ls_.Solve(theta, xi, LsMethod::kSquareLu, LsScaling::kPowerOfTwoColumns, tolerance, sol);
      if (k == 0) l.result_.condition = ls.condition;
      return PiEnd::kContinue;
    }
    bool Improve() {
      UnpackVech(sol, 1.0, Pk);
      Knext = RinvBt * Pk;
      if (!Pk.allFinite() || !Knext.allFinite()) return false;
      P_out = Pk;
      K_out = Knext;
      improved = true;
      return true;
    }

    FastKnownB& l;
    MatK K0, Kk, Knext, RinvBt;
    MatN Pk;
    Square theta;
    VecL xi, sol;
    double tolerance;
    bool improved = false;  // P_out, K_out: the last finite P_k, K_{k+1}
    MatN P_out;
    MatK K_out;
  };

  // Data: x' = (A - B K0) x, S' = vech(x x'), for every rollout at once (X' = X Acl'); S_ and
  // D_ = x1[a] x1[b] - x0[a] x0[b] (without the cancellation of the products, as the learners
  // do) with the weight of vech (2 off the diagonal). False when not finite.
  //
  // For the linear x' = Acl x the RK4 stages are fixed matrices applied to the step's start x:
  // x2 = M2 x, x3 = M3 x, x4 = M4 x and the step x+ = T x, with H = h Acl, M2 = I + H/2,
  // M3 = M2 + H^2/4, M4 = I + H + H^2/2 + H^3/4 and T = I + H + H^2/2 + H^3/6 + H^4/24 (the
  // same numbers as the stage-by-stage evaluation up to rounding). Formed once per request, they
  // make the stages of a step independent of each other, and the rollouts are interleaved.
  bool CollectData(const MatN& Acl, double window) {
    const double h = window / steps_;
    const double w1 = h / 6.0, w2 = h / 3.0;
    const MatN I = MatN::Identity();
    const MatN H = h * Acl, H2 = H * H, H3 = H2 * H, H4 = H3 * H;
    const MatN M2 = I + 0.5 * H, M3 = M2 + 0.25 * H2, M4 = I + H + 0.5 * H2 + 0.25 * H3;
    const MatN T = I + H + 0.5 * H2 + (1.0 / 6.0) * H3 + (1.0 / 24.0) * H4;
    Eigen::Matrix<double, N, N1> X = starts_.transpose();  // column r: rollout r
    Eigen::Matrix<double, N1, N1> acc = Eigen::Matrix<double, N1, N1>::Zero();  // column r: vech
    for (int k = 0; k < steps_; ++k) {
      const Eigen::Matrix<double, N, N1> X2 = M2 * X, X3 = M3 * X, X4 = M4 * X;
      for (int r = 0; r < N1; ++r)
        for (int a = 0; a < N; ++a)
          for (int b = a; b < N; ++b)
            acc(V(a, b), r) += w1 * (X(a, r) * X(b, r) + X4(a, r) * X4(b, r)) +
                               w2 * (X2(a, r) * X2(b, r) + X3(a, r) * X3(b, r));
      X = (T * X).eval();
    }
    if (!X.allFinite() || !acc.allFinite()) return false;
    for (int r = 0; r < N1; ++r)
      for (int a = 0; a < N; ++a) {
        const double x0a = starts_(r, a), da = X(a, r) - x0a;
        for (int b = a; b < N; ++b) {
          const double x0b = starts_(r, b), db = X(b, r) - x0b;
          D_(r, V(a, b)) = (a == b ? 1.0 : 2.0) * (x0a * db + da * (x0b + db));
        }
      }
    S_ = acc.transpose();
    // Each rollout's row of every iteration's system is linear in its D and S: scaling both by
    // a power of two (to max |D_r| in [1, 2)) normalizes that row in all iterations, exactly.
    for (int r = 0; r < N1; ++r) {
      const double inv = InversePowerOfTwo(D_.row(r).cwiseAbs().maxCoeff());
      D_.row(r) *= inv;
      S_.row(r) *= inv;
    }
    return true;
  }
  // Row r: x1'P x1 - x0'P x0 - 2 int (u + Kk x)' R K_{k+1} x = -int x'(Q + Kk'R Kk) x, with
  // u + Kk x = (Kk - K0) x and R K_{k+1} = B'P: the term is tr(P (L S_r + S_r L')), L = B(Kk - K0).
  void Regression(const MatN& Qk, const MatN& L, Square& theta, VecL& xi) const {
    for (int a = 0; a < N; ++a)
      for (int b = a; b < N; ++b) {
        VecL g = VecL::Zero();
        for (int c = 0; c < N; ++c) g += L(a, c) * S_.col(V(c, b)) + L(b, c) * S_.col(V(a, c));
        theta.col(V(a, b)) = D_.col(V(a, b)) - (a == b ? 1.0 : 2.0) * g;
      }
    Weights(Qk, xi);
  }
  // xi_r = -int x'Qk x over rollout r = -tr(Qk S_r)
  void Weights(const MatN& Qk, VecL& xi) const {
    xi.setZero();
    for (int a = 0; a < N; ++a)
      for (int b = a; b < N; ++b) xi -= ((a == b ? 1.0 : 2.0) * Qk(a, b)) * S_.col(V(a, b));
  }
  template <typename Mat>
  static bool Symmetric(const Mat& mat) {  // as CheckSymmetric
    const double tol = 1e-12 * std::max(1.0, mat.cwiseAbs().maxCoeff());
    return (mat - mat.transpose()).cwiseAbs().maxCoeff() <= tol;
  }
  // integral += w vech(x x'), for every rollout (row)
  static void Accumulate(const States& X, double w, Square& S) {
    for (int a = 0; a < N; ++a) {
      const VecL wa = w * X.col(a);
      for (int b = a; b < N; ++b) S.col(V(a, b)) += wa.cwiseProduct(X.col(b));
    }
  }
  MatN A_, Q_;  // the request's matrices (Load)
  MatB B_;
  MatM R_;
  struct KeptMatrices {
    long request = -1;
    MatN A, Q;
    MatB B;
    MatM R;
  };
  std::array<KeptMatrices, 4> kept_;  // the loop holds at most two outputs at a time
  States starts_;
  Square S_, D_;  // row r: rollout r; column v: vech index
  double window_;  // the fixed window (automatic_ false)
  bool automatic_;
  DataWindowRule rule_;
  int steps_;
  LearnOptions warm_, cold_;
  LeastSquares<N1, N1> ls_;  // the iteration's workspace (its state: Iteration)
  LearnResult result_;
};

}  // namespace

std::unique_ptr<FastLearner> MakeFastKnownB(Eigen::Index n, Eigen::Index m, const Eigen::MatrixXd& starts,
                                            const DataOptions& data, bool automatic, const DataWindowRule& rule,
                                            const LearnOptions& warm, const LearnOptions& cold) {
  if (starts.cols() != n * (n + 1) / 2) return nullptr;
  if (n == 2 && m == 1) return std::make_unique<FastKnownB<2, 1>>(starts, data, automatic, rule, warm, cold);
  if (n == 3 && m == 1) return std::make_unique<FastKnownB<3, 1>>(starts, data, automatic, rule, warm, cold);
  if (n == 4 && m == 1) return std::make_unique<FastKnownB<4, 1>>(starts, data, automatic, rule, warm, cold);
  if (n == 4 && m == 2) return std::make_unique<FastKnownB<4, 2>>(starts, data, automatic, rule, warm, cold);
  return nullptr;
}

namespace {

// The first gain's poles when initial_poles is not given (docs/learning.md, "The first gain"):
// the open loop's rates mirrored into the left half-plane and made distinct,
//     p_i = -(|Re lambda_(i)(A)| + i),  i = 1..n, the eigenvalues sorted by |Re lambda|,
// so the first gain keeps the system's own time scales. The paper's -1, ..., -n (what this gives
// for an open loop of integrators) made a maglev's first gain cancel its coil's -2000 rad/s
// damping, and the first Kleinman step from that slow loop asked for a -2e6 rad/s pole that the
// data of the slow loop could not evaluate (P not positive definite at t = 0).
std::vector<double> MirroredPoles(const Eigen::MatrixXd& A) {
  const Eigen::Index n = A.rows();
  std::vector<double> rates(static_cast<std::size_t>(n), 0.0);
  if (A.allFinite()) {
    const Eigen::EigenSolver<Eigen::MatrixXd> es(A, false);
    if (es.info() == Eigen::Success)
      for (Eigen::Index i = 0; i < n; ++i) rates[static_cast<std::size_t>(i)] = std::abs(es.eigenvalues()(i).real());
  }
  std::sort(rates.begin(), rates.end());
  std::vector<double> poles(rates.size());
  for (std::size_t i = 0; i < rates.size(); ++i) poles[i] = -(rates[i] + static_cast<double>(i + 1));
  return poles;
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
        distance_(n_, m_) {
    automatic_poles_ = spec_.initial_poles.empty();
    const int n1 = n_ * (n_ + 1) / 2;
    const int rollouts = spec.rt.rollouts > 0 ? spec.rt.rollouts : n1 + (model_free_ ? n_ * m_ : 0);
    starts_ = RolloutStarts(n_, rollouts);
    // known_b's automatic window follows the closed loop of each request (DataWindowRule);
    // model_free keeps 0.02 s (its exploration's frequencies are in rad/s of the window's time).
    automatic_window_ = spec.rt.window == 0.0 && !model_free_;
    data_options_.window = spec.rt.window > 0.0 ? spec.rt.window : (model_free_ ? 0.02 : window_rule_.max_window);
    data_options_.steps = spec.rt.steps > 0 ? spec.rt.steps : (model_free_ ? 4 : 2);
    if (model_free_)
      exploration_ = Exploration::SumOfSinusoids(m_, spec.rt.exploration, spec.rt.frequencies, spec.rt.max_frequency,
                                                 spec.seed);
    else if (fixed_size)
      fast_ = MakeFastKnownB(n_, m_, starts_, data_options_, automatic_window_, window_rule_, WarmOptions(spec.rt),
                             ColdOptions(spec.rt));
    if (!fast_) general_ = std::make_unique<General>(n_, m_, spec.rt);  // (its allocations only when used)
  }

  void Compute(double t, const Eigen::Ref<const Eigen::VectorXd>& x, const SdcMatrices& s, GainOutput& out) override {
    (void)t;
    out.has_P = false;
    out.request = -1;
    fast_loaded_ = fast_ && fast_->Load(s);
    if (!fast_loaded_) {  // the general checks, which name what is wrong
      if (!s.AllFinite()) return out.Fail(ModelFault::kNonFinite, "the SDC matrices are not finite", x);
      try {
        CheckCareArguments(s.A, s.B, s.Q, s.R);
      } catch (const std::invalid_argument& e) {
        return out.Fail(ModelFault::kInvalid, e.what(), x);
      }
      if (Eigen::LLT<Eigen::MatrixXd>(s.R).info() != Eigen::Success)
        return out.Fail(ModelFault::kInvalid, "R(x) must be positive definite, got R = " + Show(s.R), x);
      if (!general_) general_ = std::make_unique<General>(n_, m_, spec_.rt);  // a case the fixed path declined
    }
    ++calls_;
    // The frozen model is the experiment; the learner sees only its interval data.
    if (!fast_loaded_) general_->source.SetModel(s.A, s.B);
    const LearnResult* r = nullptr;
    if (has_committed_) {
      r = Learn(s, committed_K_, false);
      if (r != nullptr && !r->usable()) {
        ++restarts_;
        const std::string hint = Hint(s, committed_K_);
        if (first_hint_.empty()) first_hint_ = hint;
        if (warnings_.size() < 5)
          warnings_.push_back("the warm gain failed (" + r->message + (hint.empty() ? "" : "; " + hint) + ") at x = " +
                              ShowVector(x) + "; restarted from " +
                              (spec_.initial_gain.size() > 0 ? "initial_gain" : "pole placement"));
        r = nullptr;
      }
    }
    if (r == nullptr) {
      ++cold_starts_;
      if (spec_.initial_gain.size() > 0) {
        cold_K_ = spec_.initial_gain;
      } else {
        const PlaceResult k0 = Place(s.A, s.B, automatic_poles_ ? MirroredPoles(s.A) : spec_.initial_poles);
        if (k0.status != PlaceStatus::kPlaced) return out.Fail(k0.status, k0.message, x);
        cold_K_ = k0.K;
      }
      r = Learn(s, cold_K_, true);
      if (r == nullptr) return Fail(s, "the frozen model's rollouts are not finite", LearnStatus::kNonFinite, x, out);
      r = Relearn(s, r);
    }
    iterations_ += r->iterations;
    max_condition_ = std::max(max_condition_, r->condition);
    if (!r->usable()) return Fail(s, r->message, r->status, x, out);
    if (r->status == LearnStatus::kStalled) ++stalled_;
    out.K = r->K;
    if (want_P_) {
      out.P = r->P;
      out.has_P = true;
    }
    if (fast_loaded_) {
      out.request = distance_.NextRequest();
      fast_->Keep(out.request);
    } else {
      distance_.Note(s, out);
    }
    out.status = GainStatus::kOk;
  }

  void Commit(const GainOutput& out) override {
    if (!out.ok()) return;
    committed_K_ = out.K;
    has_committed_ = true;
    if (fast_ && fast_->Kept(out.request, kept_A_, kept_B_, kept_Q_, kept_R_))
      distance_.Measure(kept_A_, kept_B_, kept_Q_, kept_R_, out.K);
    else
      distance_.Commit(out);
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
    r.warnings = warnings_;
    distance_.AddTo(r);
    if (restarts_ > 0)
      r.warnings.insert(r.warnings.begin(), std::to_string(restarts_) + " of " + std::to_string(calls_) +
                                                " requests restarted from the first gain after the warm gain failed" +
                                                (first_hint_.empty() ? "" : " (first: " + first_hint_ + ")"));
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

  // A cold start learns twice: to convergence on the data of the first gain, then again from
  // the learned gain on that gain's own data, the closed loop the warm requests will see. The
  // first gain is a guess whose loop can be far from the optimum's, and the floor of its data is
  // then the run's gain error (the cart-pole's first gain, the pendulum pole mirrored: 4.7e-7,
  // against 1.3e-8 with the second pass). The second result is taken only when usable.
  const LearnResult* Relearn(const SdcMatrices& s, const LearnResult* first) {
    if (!first->usable()) return first;
    first_ = *first;  // the learner's storage is reused by the next call
    iterations_ += first_.iterations;
    const LearnResult* second = Learn(s, first_.K, true);
    return second != nullptr && second->usable() ? second : &first_;
  }

  // The window of data collected under K0 at these matrices (DataWindowRule when automatic).
  double WindowOf(const SdcMatrices& s, const Eigen::MatrixXd& K0) const {
    return automatic_window_ ? window_rule_.WindowFor(s.A - s.B * K0) : data_options_.window;
  }
  // The data window as the cause of a failure under K0, or "" (WindowHint; failures only).
  std::string Hint(const SdcMatrices& s, const Eigen::MatrixXd& K0) const {
    const Eigen::MatrixXd Acl = s.A - s.B * K0;
    return WindowHint(WindowOf(s, K0), FastestRate(Acl));
  }
  // A request that failed from the first gain cold_K_: the learner's message with its cause
  // when the window is long for the loop.
  void Fail(const SdcMatrices& s, const std::string& message, LearnStatus status, const Eigen::Ref<const Eigen::VectorXd>& x,
            GainOutput& out) const {
    const std::string hint = Hint(s, cold_K_);
    out.Fail(status, message + (hint.empty() ? "" : "; " + hint), x);
  }

  // Data from the frozen model under K0 (plus exploration for model_free), then the learner.
  // Null when the rollouts are not finite.
  const LearnResult* Learn(const SdcMatrices& s, const Eigen::MatrixXd& K0, bool cold) {
    if (fast_loaded_) return fast_->Learn(K0, cold);  // at the matrices Load took
    General& g = *general_;
    if (automatic_window_) data_options_.window = WindowOf(s, K0);
    if (!g.source.Rollouts(K0, starts_, exploration_, data_options_, g.data)) return nullptr;
    if (model_free_) return &(cold ? g.cold_free : g.warm_free).Learn(g.data, s.Q, s.R, K0);
    return &(cold ? g.cold : g.warm).Learn(g.data, s.B, s.Q, s.R, K0);
  }

  // The general-size data source and learners (warm: the request's iterations; cold: to
  // convergence from the first gain).
  struct General {
    General(int n, int m, const RealTimeIrlOptions& rt)
        : source(Eigen::MatrixXd::Zero(n, n), Eigen::MatrixXd::Zero(n, m)),
          warm(n, m, WarmOptions(rt)),
          cold(n, m, ColdOptions(rt)),
          warm_free(n, m, WarmOptions(rt)),
          cold_free(n, m, ColdOptions(rt)) {}
    LinearDataSource source;
    KnownBLearner warm, cold;
    ModelFreeLearner warm_free, cold_free;
    IntervalData data;
  };

  IrlSdreSpec spec_;
  int n_, m_;
  bool model_free_;
  GainDistance distance_;
  std::unique_ptr<FastLearner> fast_;  // the fixed-size known_b path, for the sizes it is made for
  std::unique_ptr<General> general_;   // every other case
  bool fast_loaded_ = false;           // this request runs on the fixed path
  Eigen::MatrixXd kept_A_, kept_B_, kept_Q_, kept_R_;  // a committed request's matrices
  Eigen::MatrixXd starts_;
  bool automatic_poles_ = false;  // initial_poles not given: MirroredPoles at each cold start
  DataOptions data_options_;  // the general path's window is set per request when automatic
  bool automatic_window_ = false;
  DataWindowRule window_rule_;
  Eigen::MatrixXd cold_K_;   // the first gain of the last cold start
  LearnResult first_;        // the first pass of the last cold start (Relearn)
  std::string first_hint_;   // the window hint of the first restart, if any
  Exploration exploration_;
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
