#include <sdre/control/learning.hpp>
#include <sdre/linalg/lyapunov.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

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
  const Eigen::VectorXd& s = svd.singularValues();
  const double smax = s.size() > 0 ? s(0) : 0.0;
  int rank = 0;
  for (Eigen::Index i = 0; i < s.size(); ++i)
    if (s(i) > tol * smax) ++rank;
  r.rank = rank;
  r.condition = s(s.size() - 1) > 0.0 ? smax / s(s.size() - 1) : std::numeric_limits<double>::infinity();
}

// min ||theta x - xi|| with the rows normalized, then the columns equilibrated; the condition
// number of the equilibrated matrix when asked (SVD), otherwise column-pivoting QR. The rows are
// normalized because the data are consistent up to rounding: scaling a row does not move the
// exact solution, and intervals of large states (the start of a trajectory) no longer outweigh
// the rest (on the engine example with 400 intervals this lowers the error of P from 1e-8..5e-8
// to 3e-9..1.3e-8 over four noise realizations; docs/learning.md).
// rank: of the equilibrated matrix, by the decomposition's own threshold (a singular system is
// reported, not solved).
double SolveLs(Eigen::MatrixXd& theta, Eigen::VectorXd& xi, Eigen::MatrixXd& scaled, Eigen::VectorXd& scale,
               Eigen::VectorXd& sol, bool want_condition, Eigen::Index& rank) {
  for (Eigen::Index i = 0; i < theta.rows(); ++i) {
    const double r = theta.row(i).norm();
    if (r > 0.0 && std::isfinite(r)) {
      theta.row(i) /= r;
      xi(i) /= r;
    }
  }
  Equilibrate(theta, scaled, scale);
  double cond = 0.0;
  if (want_condition) {
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(scaled, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Eigen::VectorXd& s = svd.singularValues();
    cond = s(s.size() - 1) > 0.0 ? s(0) / s(s.size() - 1) : std::numeric_limits<double>::infinity();
    rank = svd.rank();
    sol = svd.solve(xi);
  } else {
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(scaled);
    rank = qr.rank();
    sol = qr.solve(xi);
  }

  sol.array() /= scale.array();
  return cond;
}

// x1[a] x1[b] - x0[a] x0[b] as x0[a] d[b] + d[a] x0[b] + d[a] d[b] with d = x1 - x0: the
// products of the states themselves cancel (their rounding, eps |x|^2, would be the data's floor
// on slow states, amplified by the condition number).
double DeltaProduct(const IntervalData& d, Eigen::Index i, Eigen::Index a, Eigen::Index b) {
  const double x0a = d.x0(a, i), x0b = d.x0(b, i);
  const double da = d.x1(a, i) - x0a, db = d.x1(b, i) - x0b;
  return x0a * db + da * x0b + da * db;
}

const char* What(LearnStatus s) {
  switch (s) {
    case LearnStatus::kConverged: return "converged";
    case LearnStatus::kCompleted: return "completed the requested iterations";
    case LearnStatus::kStalled: return "stalled at the floor of the data";
    case LearnStatus::kMaxIterations: return "reached max_iterations";
    default: return "";
  }
}

// The policy iteration shared by both learners. fill(Kk, Qk) forms theta_ and xi_; unpack(sol,
// P, Knext) reads the unknowns.
template <typename Fill, typename Unpack>
void Iterate(const LearnOptions& o, Eigen::Index n, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
             const Eigen::MatrixXd& K0, Eigen::MatrixXd& theta, Eigen::VectorXd& xi, Eigen::MatrixXd& scaled,
             Eigen::VectorXd& scale, Eigen::VectorXd& sol, Eigen::MatrixXd& Qk, Eigen::MatrixXd& Kk,
             Eigen::MatrixXd& Knext, LearnResult& r, Fill fill, Unpack unpack) {
  Kk = K0;
  const int cap = o.iterations > 0 ? o.iterations : o.max_iterations;
  double previous = std::numeric_limits<double>::infinity();
  Eigen::MatrixXd P(n, n);
  for (int k = 0; k < cap; ++k) {
    Qk = Q;
    Qk.noalias() += Kk.transpose() * R * Kk;
    fill(Kk, Qk);
    Eigen::Index rank = 0;
    const double cond = SolveLs(theta, xi, scaled, scale, sol, o.condition_per_iteration, rank);
    r.iterations = k + 1;
    if (rank < theta.cols()) {
      r.status = LearnStatus::kRankDeficient;
      r.message = "iteration " + std::to_string(k) + ": the least-squares matrix has rank " + std::to_string(rank) +
                  " of " + std::to_string(theta.cols()) +
                  " (the data do not determine the unknowns under this gain); give richer data or another K0";
      return;
    }
    unpack(sol, P, Knext);
    if (!P.allFinite() || !Knext.allFinite()) {
      r.status = LearnStatus::kNonFinite;
      r.message = "iteration " + std::to_string(k) + ": the learned P or K is not finite";
      return;
    }
    r.P = P;
    r.K = Knext;
    if (Eigen::LLT<Eigen::MatrixXd>(P).info() != Eigen::Success) {
      r.status = LearnStatus::kNotPositiveDefinite;
      r.message = "iteration " + std::to_string(k) +
                  ": the learned P is not positive definite (K_k does not stabilize the plant, or the data are "
                  "biased or inconsistent); give a stabilizing K0 or more accurate data";
      return;
    }
    const double change = (Knext - Kk).norm();
    const double s = std::max(1.0, Knext.norm());
    r.history.push_back({k, change, cond});
    LearnStatus end = LearnStatus::kNotRun;
    if (change <= o.tolerance * s)
      end = LearnStatus::kConverged;
    else if (k >= 1 && change <= o.stall * s && change > 0.5 * previous)
      end = LearnStatus::kStalled;
    else if (o.iterations > 0 && k + 1 == o.iterations)
      end = LearnStatus::kCompleted;
    if (end != LearnStatus::kNotRun) {
      r.status = end;
      r.message = std::string(What(end)) + " after " + std::to_string(k + 1) + " iterations (||dK|| = " +
                  detail::FormatG(change, 3) + ")";
      return;
    }
    previous = change;
    Kk.swap(Knext);
  }
  r.status = LearnStatus::kMaxIterations;
  r.message = "reached max_iterations = " + std::to_string(cap) + " (||dK|| = " + detail::FormatG(previous, 3) + ")";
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
  Iterate(options_, n, Q, R, K0, theta_, xi_, scaled_, scale_, sol_, Qk_, Kk_, Knext_, result_, fill, unpack);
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
  Iterate(options_, n, Q, R, K0, theta_, xi_, scaled_, scale_, sol_, Qk_, Kk_, Knext_, result_, fill, unpack);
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
