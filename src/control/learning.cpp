#include <sdre/control/learning.hpp>
#include <sdre/linalg/lyapunov.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "control/learn_outcome.hpp"
#include "detail/checks.hpp"

namespace sdre {

Eigen::MatrixXd IntervalData::SMatrix(Eigen::Index i) const {
  Eigen::MatrixXd out(n, n);
  for (Eigen::Index a = 0; a < n; ++a)
    for (Eigen::Index b = a; b < n; ++b) out(a, b) = out(b, a) = S(VechIndex(n, a, b), i);
  return out;
}

Eigen::MatrixXd IntervalData::WMatrix(Eigen::Index i) const {
  return Eigen::Map<const Eigen::MatrixXd>(W.col(i).data(), n, m);
}

void IntervalData::Check() const {
  if (n < 1 || m < 1)
    throw std::invalid_argument("interval data: n and m must be >= 1, got n = " + std::to_string(n) +
                                ", m = " + std::to_string(m));
  const Eigen::Index l = x0.cols();
  const auto shape = [&](const char* name, const Eigen::MatrixXd& M, Eigen::Index rows) {
    if (M.rows() != rows || M.cols() != l)
      throw std::invalid_argument(std::string("interval data: ") + name + " must be " + std::to_string(rows) +
                                  " x " + std::to_string(l) + ", got " + std::to_string(M.rows()) + " x " +
                                  std::to_string(M.cols()));
    for (Eigen::Index i = 0; i < l; ++i)
      if (!M.col(i).allFinite())
        throw std::invalid_argument(std::string("interval data: ") + name + " of row " + std::to_string(i) +
                                    " is not finite");
  };
  shape("x0", x0, n);
  shape("x1", x1, n);
  shape("S", S, VechSize(n));
  shape("W", W, n * m);
}

bool LearnOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& msg) {
    if (why != nullptr) *why = msg;
    return false;
  };
  if (!(tolerance >= 0.0) || !std::isfinite(tolerance))
    return fail("tolerance must be >= 0 and finite, got " + detail::FormatG(tolerance));
  if (!(stall >= 0.0) || !std::isfinite(stall)) return fail("stall must be >= 0 and finite, got " + detail::FormatG(stall));
  if (max_iterations < 1) return fail("max_iterations must be >= 1, got " + std::to_string(max_iterations));
  if (iterations < 0) return fail("iterations must be >= 0 (0: iterate to the tolerance), got " + std::to_string(iterations));
  if (!(rank_tolerance > 0.0 && rank_tolerance < 1.0))
    return fail("rank_tolerance must be in (0, 1), got " + detail::FormatG(rank_tolerance));
  return true;
}

namespace {

void CheckSizes(Eigen::Index n, Eigen::Index m, const LearnOptions& options, const char* who) {
  if (n < 1 || m < 1)
    throw std::invalid_argument(std::string(who) + ": n and m must be >= 1, got n = " + std::to_string(n) +
                                ", m = " + std::to_string(m));
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument(std::string(who) + ": " + why);
}

void CheckWeights(Eigen::Index n, Eigen::Index m, const IntervalData& data, const Eigen::MatrixXd& Q,
                  const Eigen::MatrixXd& R, const Eigen::MatrixXd& K0) {
  if (data.n != n || data.m != m)
    throw std::invalid_argument("interval data of n = " + std::to_string(data.n) + ", m = " + std::to_string(data.m) +
                                " given to a learner of n = " + std::to_string(n) + ", m = " + std::to_string(m));
  data.Check();
  detail::CheckSquare("Q", Q, n);
  detail::CheckSquare("R", R, m);
  detail::CheckSize("K0", K0, m, n);
  detail::CheckFinite("Q", Q);
  detail::CheckFinite("R", R);
  detail::CheckFinite("K0", K0);
  detail::CheckSymmetric("Q", Q);
  detail::CheckSymmetric("R", R);
  if (Eigen::LLT<Eigen::MatrixXd>(R).info() != Eigen::Success)
    throw std::invalid_argument("R must be positive definite, got R = " + detail::Show(R));
}

// Equilibrates the columns of M into `scaled` (norm 1, a zero column left alone) with the
// scales in `scale`.
void Equilibrate(const Eigen::MatrixXd& M, Eigen::MatrixXd& scaled, Eigen::VectorXd& scale) {
  scaled = M;
  scale.resize(M.cols());
  for (Eigen::Index j = 0; j < M.cols(); ++j) {
    const double s = M.col(j).norm();
    scale(j) = s > 0.0 ? s : 1.0;
    scaled.col(j) /= scale(j);
  }
}

// The rank test (docs/learning.md, Algorithm J step 0): rank and cond of the equilibrated data
// matrix. Its columns: the N1 entries of vech S, and for the model-free learner the nm of W.
void RankTest(const IntervalData& d, bool with_w, double tol, LearnResult& r) {
  const Eigen::Index n1 = VechSize(d.n);
  const Eigen::Index cols = n1 + (with_w ? d.n * d.m : 0);
  r.unknowns = static_cast<int>(cols);
  if (d.rows() < cols) {
    r.rank = static_cast<int>(d.rows());
    r.condition = std::numeric_limits<double>::infinity();
    return;
  }
  Eigen::MatrixXd M(d.rows(), cols);
  M.leftCols(n1) = d.S.transpose();
  if (with_w) M.rightCols(d.n * d.m) = d.W.transpose();
  Eigen::MatrixXd scaled;
  Eigen::VectorXd scale;
  Equilibrate(M, scaled, scale);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(scaled);
  const detail::RankReport report = detail::NumericalRank(svd.singularValues(), tol);
  r.rank = report.rank;
  r.condition = report.condition;
}

// x1[a] x1[b] - x0[a] x0[b] as x0[a] d[b] + d[a] x0[b] + d[a] d[b] with d = x1 - x0: the
// products of the states themselves cancel (their rounding, eps |x|^2, would be the data's floor
// on slow states, amplified by the condition number).
double DeltaProduct(const IntervalData& d, Eigen::Index i, Eigen::Index a, Eigen::Index b) {
  const double x0a = d.x0(a, i), x0b = d.x0(b, i);
  const double da = d.x1(a, i) - x0a, db = d.x1(b, i) - x0b;
  return x0a * db + da * x0b + da * db;
}

// Both off-policy learners as a Problem of detail::PolicyIterate. fill(Kk, Qk) forms theta and
// xi of the data under K_k; unpack(sol, P, Knext) reads the unknowns. The least squares have
// their rows and columns to unit norm (docs/learning.md: the data are consistent up to
// rounding, so scaling a row does not move the exact solution, and intervals of large states no
// longer outweigh the rest; on the engine example with 400 intervals the error of P went from
// 1e-8..5e-8 to 3e-9..1.3e-8 over four noise realizations), solved by SVD when the condition is
// recorded per iteration, by column-pivoting QR otherwise.
template <typename Fill, typename Unpack>
struct OffPolicyIteration {
  const LearnOptions& o;
  const Eigen::MatrixXd& Q;
  const Eigen::MatrixXd& R;
  Eigen::MatrixXd& theta;
  Eigen::VectorXd& xi;
  Eigen::VectorXd& sol;
  Eigen::MatrixXd& Qk;
  Eigen::MatrixXd& Kk;
  Eigen::MatrixXd& Knext;
  Eigen::MatrixXd& Pk;
  detail::LeastSquares<Eigen::Dynamic, Eigen::Dynamic>& ls;
  LearnResult& r;
  Fill fill;
  Unpack unpack;

  int Unknowns() const { return static_cast<int>(theta.cols()); }
  const Eigen::MatrixXd& P() const { return Pk; }
  double Change() const { return (Knext - Kk).norm(); }
  const Eigen::MatrixXd& Next() const { return Knext; }
  void Record(int k, double change, const detail::RankReport& report) { r.history.push_back({k, change, report.condition}); }
  void Advance() { Kk.swap(Knext); }

  detail::PiEnd Evaluate(int, detail::RankReport& report) {
    Qk = Q;
    Qk.noalias() += Kk.transpose() * R * Kk;
    fill(Kk, Qk);
    const detail::LsMethod method = o.condition_per_iteration ? detail::LsMethod::kSvd : detail::LsMethod::kPivotedQr;
    // rank_tolerance is the data's test before the iterations (RankTest); each iteration's solve
    // counts its rank by the decomposition's own threshold (Eigen's: eps times the number of
    // unknowns), as before the core was shared: 1 s of the engine log (cond about 3.6e10) passes
    // the data test and must stall at the published level, not stop as rank-deficient.
    const double own_threshold = std::numeric_limits<double>::epsilon() * static_cast<double>(theta.cols());
    report = ls.Solve(theta, xi, method, detail::LsScaling::kUnitRowsAndColumns, own_threshold, sol);
    return detail::PiEnd::kContinue;
  }
  bool Improve() {
    unpack(sol, Pk, Knext);
    if (!Pk.allFinite() || !Knext.allFinite()) return false;
    r.P = Pk;
    r.K = Knext;
    return true;
  }
};

const char* What(LearnStatus s) {
  switch (s) {
    case LearnStatus::kConverged: return "converged";
    case LearnStatus::kCompleted: return "completed the requested iterations";
    case LearnStatus::kStalled: return "stalled at the floor of the data";
    case LearnStatus::kMaxIterations: return "reached max_iterations";
    default: return "";
  }
}

LearnStatus StatusOf(detail::PiEnd end) {
  switch (end) {
    case detail::PiEnd::kConverged: return LearnStatus::kConverged;
    case detail::PiEnd::kStalled: return LearnStatus::kStalled;
    case detail::PiEnd::kCompleted: return LearnStatus::kCompleted;
    case detail::PiEnd::kMaxIterations: return LearnStatus::kMaxIterations;
    case detail::PiEnd::kRankDeficient: return LearnStatus::kRankDeficient;
    case detail::PiEnd::kNonFinite: return LearnStatus::kNonFinite;
    case detail::PiEnd::kNotPositiveDefinite: return LearnStatus::kNotPositiveDefinite;
    case detail::PiEnd::kContinue: break;
  }
  return LearnStatus::kNotRun;
}

void StartResult(LearnResult& r) {
  r = LearnResult{};
}

bool RankFails(LearnResult& r, const IntervalData& d, bool model_free) {
  if (r.rank >= r.unknowns) return false;
  r.status = LearnStatus::kRankDeficient;
  const std::string need = model_free ? "n(n+1)/2 + mn = " : "n(n+1)/2 = ";
  if (d.rows() < r.unknowns)
    r.message = "rank_deficient: " + std::to_string(d.rows()) + " intervals cannot determine " + need +
                std::to_string(r.unknowns) + " unknowns; give at least that many intervals (shorter intervals or more data)";
  else
    r.message = "rank_deficient: the data matrix has rank " + std::to_string(r.rank) + " of " + need +
                std::to_string(r.unknowns) +
                (model_free ? " (the input carries too little exploration beyond the feedback: add a probing signal)"
                            : " (the states do not span the symmetric matrices: start rollouts in more directions)");
  return true;
}

}  // namespace

KnownBLearner::KnownBLearner(Eigen::Index n, Eigen::Index m, const LearnOptions& options)
    : n_(n), m_(m), options_(options) {
  CheckSizes(n, m, options, "known_b learner");
}

const LearnResult& KnownBLearner::Learn(const IntervalData& d, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                                        const Eigen::MatrixXd& R, const Eigen::MatrixXd& K0) {
  CheckWeights(n_, m_, d, Q, R, K0);
  detail::CheckSize("B", B, n_, m_);
  detail::CheckFinite("B", B);
  StartResult(result_);
  RankTest(d, false, options_.rank_tolerance, result_);
  if (RankFails(result_, d, false)) return result_;
  const Eigen::Index n = n_, l = d.rows(), n1 = VechSize(n);
  theta_.resize(l, n1);
  xi_.resize(l);
  BtRinv_ = R.llt().solve(B.transpose());  // R^-1 B'
  Eigen::MatrixXd G(n, n), Si(n, n);
  auto fill = [&](const Eigen::MatrixXd& Kk, const Eigen::MatrixXd& Qk) {
    for (Eigen::Index i = 0; i < l; ++i) {
      for (Eigen::Index a = 0; a < n; ++a)
        for (Eigen::Index b = a; b < n; ++b) Si(a, b) = Si(b, a) = d.S(VechIndex(n, a, b), i);
      const Eigen::Map<const Eigen::MatrixXd> Wi(d.W.col(i).data(), n, m_);
      G.noalias() = B * (Kk * Si + Wi.transpose());
      double trace = 0.0;
      for (Eigen::Index a = 0; a < n; ++a) {
        theta_(i, VechIndex(n, a, a)) = DeltaProduct(d, i, a, a) - 2.0 * G(a, a);
        trace += Qk(a, a) * Si(a, a);
        for (Eigen::Index b = a + 1; b < n; ++b) {
          theta_(i, VechIndex(n, a, b)) = 2.0 * DeltaProduct(d, i, a, b) - 2.0 * (G(a, b) + G(b, a));
          trace += 2.0 * Qk(a, b) * Si(a, b);
        }
      }
      xi_(i) = -trace;
    }
  };
  auto unpack = [&](const Eigen::VectorXd& sol, Eigen::MatrixXd& P, Eigen::MatrixXd& Knext) {
    for (Eigen::Index a = 0; a < n; ++a)
      for (Eigen::Index b = a; b < n; ++b) P(a, b) = P(b, a) = sol(VechIndex(n, a, b));
    Knext.noalias() = BtRinv_ * P;
  };
  Kk_ = K0;
  Eigen::MatrixXd P(n, n);
  detail::LeastSquares<Eigen::Dynamic, Eigen::Dynamic> ls;
  OffPolicyIteration<decltype(fill), decltype(unpack)> problem{options_, Q,  R,  theta_, xi_, sol_,    Qk_,
                                                               Kk_,      Knext_, P, ls,   result_, fill, unpack};
  detail::PiTrace trace;
  const detail::PiEnd end =
      detail::PolicyIterate(detail::RuleOf(options_), detail::Definiteness::kChecked, problem, trace);
  detail::SetLearnOutcome(end, trace, detail::Explain::kAlways, options_, result_);
  return result_;
}

ModelFreeLearner::ModelFreeLearner(Eigen::Index n, Eigen::Index m, const LearnOptions& options)
    : n_(n), m_(m), options_(options) {
  CheckSizes(n, m, options, "model_free learner");
}

const LearnResult& ModelFreeLearner::Learn(const IntervalData& d, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                                           const Eigen::MatrixXd& K0) {
  CheckWeights(n_, m_, d, Q, R, K0);
  StartResult(result_);
  RankTest(d, true, options_.rank_tolerance, result_);
  if (RankFails(result_, d, true)) return result_;
  const Eigen::Index n = n_, m = m_, l = d.rows(), n1 = VechSize(n);
  theta_.resize(l, n1 + n * m);
  xi_.resize(l);
  Eigen::MatrixXd Si(n, n);
  H_.resize(n, m);
  Eigen::MatrixXd G(n, m);
  auto fill = [&](const Eigen::MatrixXd& Kk, const Eigen::MatrixXd& Qk) {
    for (Eigen::Index i = 0; i < l; ++i) {
      for (Eigen::Index a = 0; a < n; ++a)
        for (Eigen::Index b = a; b < n; ++b) Si(a, b) = Si(b, a) = d.S(VechIndex(n, a, b), i);
      const Eigen::Map<const Eigen::MatrixXd> Wi(d.W.col(i).data(), n, m);
      H_.noalias() = Si * Kk.transpose();
      H_ += Wi;
      G.noalias() = H_ * R;
      double trace = 0.0;
      for (Eigen::Index a = 0; a < n; ++a) {
        theta_(i, VechIndex(n, a, a)) = DeltaProduct(d, i, a, a);
        trace += Qk(a, a) * Si(a, a);
        for (Eigen::Index b = a + 1; b < n; ++b) {
          theta_(i, VechIndex(n, a, b)) = 2.0 * DeltaProduct(d, i, a, b);
          trace += 2.0 * Qk(a, b) * Si(a, b);
        }
      }
      for (Eigen::Index dd = 0; dd < n; ++dd)
        for (Eigen::Index c = 0; c < m; ++c) theta_(i, n1 + c + m * dd) = -2.0 * G(dd, c);
      xi_(i) = -trace;
    }
  };
  auto unpack = [&](const Eigen::VectorXd& sol, Eigen::MatrixXd& P, Eigen::MatrixXd& Knext) {
    for (Eigen::Index a = 0; a < n; ++a)
      for (Eigen::Index b = a; b < n; ++b) P(a, b) = P(b, a) = sol(VechIndex(n, a, b));
    Knext.resize(m, n);
    for (Eigen::Index dd = 0; dd < n; ++dd)
      for (Eigen::Index c = 0; c < m; ++c) Knext(c, dd) = sol(n1 + c + m * dd);
  };
  Kk_ = K0;
  Eigen::MatrixXd P(n, n);
  detail::LeastSquares<Eigen::Dynamic, Eigen::Dynamic> ls;
  OffPolicyIteration<decltype(fill), decltype(unpack)> problem{options_, Q,  R,  theta_, xi_, sol_,    Qk_,
                                                               Kk_,      Knext_, P, ls,   result_, fill, unpack};
  detail::PiTrace trace;
  const detail::PiEnd end =
      detail::PolicyIterate(detail::RuleOf(options_), detail::Definiteness::kChecked, problem, trace);
  detail::SetLearnOutcome(end, trace, detail::Explain::kAlways, options_, result_);
  return result_;
}

LearnResult LearnKnownB(const IntervalData& data, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                        const Eigen::MatrixXd& R, const Eigen::MatrixXd& K0, const LearnOptions& options) {
  KnownBLearner learner(data.n, data.m, options);
  return learner.Learn(data, B, Q, R, K0);
}

LearnResult LearnModelFree(const IntervalData& data, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                           const Eigen::MatrixXd& K0, const LearnOptions& options) {
  ModelFreeLearner learner(data.n, data.m, options);
  return learner.Learn(data, Q, R, K0);
}

namespace detail {

StopRule RuleOf(const LearnOptions& o) {
  StopRule rule;
  rule.tolerance = o.tolerance;
  rule.stall = o.stall;
  rule.iterations = o.iterations;
  rule.max_iterations = o.max_iterations;
  rule.scale = StopRule::Scale::kRelative;
  return rule;
}

void SetLearnOutcome(PiEnd end, const PiTrace& trace, Explain explain, const LearnOptions& o, LearnResult& r) {
  r.status = StatusOf(end);
  r.iterations = trace.iterations;
  if (trace.iterations > 0) r.rank = trace.ls.rank;  // the last least-squares matrix's
  const std::string k = std::to_string(trace.iterations - 1);
  switch (end) {
    case PiEnd::kRankDeficient:
      r.message = "iteration " + k + ": the least-squares matrix has rank " + std::to_string(trace.ls.rank) + " of " +
                  std::to_string(r.unknowns) +
                  " (the data do not determine the unknowns under this gain); give richer data or another K0";
      return;
    case PiEnd::kNonFinite:
      r.message = "iteration " + k + ": the learned P or K is not finite";
      return;
    case PiEnd::kNotPositiveDefinite:
      r.message = "iteration " + k +
                  ": the learned P is not positive definite (K_k does not stabilize the plant, or the data are "
                  "biased or inconsistent); give a stabilizing K0 or more accurate data";
      return;
    case PiEnd::kMaxIterations:
      r.message = "reached max_iterations = " + std::to_string(RuleOf(o).Cap()) + " (||dK|| = " +
                  FormatG(trace.previous, 3) + ")";
      return;
    default:  // a usable end: its message only when asked (the fast path allocates nothing then)
      if (explain == Explain::kAlways)
        r.message = std::string(What(r.status)) + " after " + std::to_string(trace.iterations) +
                    " iterations (||dK|| = " + FormatG(trace.change, 3) + ")";
      return;
  }
}

}  // namespace detail

double DataWindowRule::Window(double rate) const {
  if (!(rate > 0.0) || !std::isfinite(rate)) return max_window;
  return std::min(max_window, time_constants / rate);
}

std::string WindowHint(double window, double rate) {
  if (!(window > 0.0) || !(rate > 0.0) || !std::isfinite(rate) || !(window * rate > kLongWindow)) return "";
  const double tau = 1.0 / rate;
  const DataWindowRule rule;
  return "the data window " + detail::FormatG(window, 3) + " s is " + detail::FormatG(window * rate, 3) +
         "x the closed loop's time constant " + detail::FormatG(tau, 3) + " s (fastest eigenvalue modulus " +
         detail::FormatG(rate, 4) + " rad/s of A - B K): RK4 data over it are inaccurate or diverge; leave window "
         "automatic (" + detail::FormatG(rule.time_constants, 3) + " time constants) or set window <= " +
         detail::FormatG(rule.time_constants * tau, 3);
}

KleinmanIterates Kleinman(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                          const Eigen::MatrixXd& R, const Eigen::MatrixXd& K0, int count) {
  const Eigen::Index n = A.rows(), m = B.cols();
  detail::CheckSquare("A", A, n);
  detail::CheckSize("B", B, n, m);
  detail::CheckSquare("Q", Q, n);
  detail::CheckSquare("R", R, m);
  detail::CheckSize("K0", K0, m, n);
  KleinmanIterates out;
  const Eigen::MatrixXd RinvBt = R.llt().solve(B.transpose());
  Eigen::MatrixXd K = K0;
  for (int k = 0; k < count; ++k) {
    const Eigen::MatrixXd Ak = A - B * K;
    const Eigen::MatrixXd Qk = Q + K.transpose() * R * K;
    Eigen::MatrixXd P = SolveLyapunov(Ak, Qk);
    P = 0.5 * (P + P.transpose()).eval();
    K = RinvBt * P;
    out.P.push_back(P);
    out.K.push_back(K);
  }
  return out;
}

}  // namespace sdre
