#include <sdre/linalg/care.hpp>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <sdre/linalg/lyapunov.hpp>

#include "linalg/axis_check.hpp"
#include "linalg/lapack.hpp"
#include "linalg/care_small.hpp"
#include "detail/checks.hpp"

namespace sdre {

// CareOptions::IsValid: care_option_keys.cpp, beside the table of its keys.

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using Cplx = std::complex<double>;

// G = B R^-1 B' through the Cholesky factor of R, so that G is symmetric positive
// semi-definite to rounding and R^-1 is never formed.
MatrixXd InputWeight(const MatrixXd& B, const Eigen::LLT<MatrixXd>& r_chol) {
  const MatrixXd W = r_chol.matrixL().solve(B.transpose());  // L^-1 B', m x n
  return W.transpose() * W;
}


// The eigenvalues of M: LAPACK's dgeev from order detail::kLapackFromOrder on (Eigen's below it,
// or when dgeev fails); false when the QR iteration fails.
bool Eigenvalues(const MatrixXd& M, Eigen::VectorXcd& lambda) {
  if (M.rows() >= detail::kLapackFromOrder && detail::LapackEigenvalues(M, lambda)) return true;
  Eigen::EigenSolver<MatrixXd> es(M, /*computeEigenvectors=*/false);
  if (es.info() != Eigen::Success) return false;
  lambda = es.eigenvalues();
  return true;
}

double SpectralAbscissa(const MatrixXd& M) {
  if (M.size() == 0) return -std::numeric_limits<double>::infinity();
  Eigen::VectorXcd lambda;
  if (!Eigenvalues(M, lambda)) return std::numeric_limits<double>::quiet_NaN();
  return lambda.real().maxCoeff();
}

// Smallest singular value of [A - s I, B] (PBH test for the mode s), relative to scale.
double PbhMeasure(const MatrixXd& A, const MatrixXd& B, Cplx s, double scale) {
  const Eigen::Index n = A.rows();
  Eigen::MatrixXcd M(n, n + B.cols());
  M.leftCols(n) = A.cast<Cplx>() - s * Eigen::MatrixXcd::Identity(n, n);
  M.rightCols(B.cols()) = B.cast<Cplx>();
  // Divide and conquer (Jacobi below 16 columns): one-sided Jacobi on 100 x 101 complex took
  // 70 ms, and Diagnose may need it for every mode of a defective A (scenario-hang-10).
  Eigen::BDCSVD<Eigen::MatrixXcd> svd(M);
  return svd.singularValues()(svd.singularValues().size() - 1) / scale;
}

struct Diagnosis {
  bool found = false;
  CareStatus status = CareStatus::kSolved;
  std::string message;
  /// Set when nothing is proven but a mode with Re >= 0 is nearly uncontrollable (see
  /// kNearlyUncontrollable): the words that explain a failure without changing its status.
  std::string hint;
};

// Within this relative distance, Diagnose() calls a mode with Re >= 0 uncontrollable: its coupling
// to the inputs, ||y B|| / (||y|| ||B||) for its left eigenvector y, is then within 1e-10 of none,
// and a stabilizing P, if any, would be of order 1 / delta^2 >= 1e20 times the problem's scale
// along it (the scalar case: 2 a p - b^2 p^2 / r + q = 0 gives p ~ 2 a r / b^2), beyond what a
// double can resolve next to the well-controlled modes.
constexpr double kUncontrollable = 1e-10;

// Up to this relative distance a mode with Re >= 0 is *nearly* uncontrollable, and a failed solve
// says so (with the distance) without changing its status: a stabilizing P exists, but of order
// 1 / delta^2 along the mode, so at delta = 1e-6 its size is 1e12 times the well-controlled
// modes' and the basis [U11; U21] of the stable subspace approaches rcond(U11) ~ min_rcond
// (1e-13). Measured on two reproducers whose pair loses stabilizability at a state (A = diag(1,
// -1), B = [d; 1], n = 2; the cart-pole at theta = pi/2 - d, n = 4): solved at delta = 5e-7 and
// 1e-6, ill_conditioned from delta = 3e-7 down to 1e-9. The same 1e-6 is the lean 2 x 1 path's
// "nearly uncontrollable" (sin of the angle between b and Ab). The distance is constructive: B
// changed by -y'(y B) / ||y||^2, of relative size delta, makes the mode exactly uncontrollable.
constexpr double kNearlyUncontrollable = 1e-6;

std::string ShowNumber(double v) {
  std::ostringstream os;
  os.precision(3);
  os << v;
  return os.str();
}

std::string ShowMode(Cplx s) {
  std::ostringstream os;
  os << s.real();
  if (s.imag() != 0.0) os << (s.imag() > 0 ? "+" : "") << s.imag() << "i";
  return os.str();
}

// The modes Diagnose() examines: A's eigenvalues with right eigenvectors V (columns) and left
// ones W (rows, W V = I), LAPACK's from detail::kLapackFromOrder on (Eigen's below it, or when
// dgeev fails). False when the QR iteration fails.
struct Modes {
  Eigen::VectorXcd lambda;
  Eigen::MatrixXcd V, W;
  double a_norm = 0.0;

  bool Compute(const MatrixXd& A) {
    a_norm = A.norm();
    if (A.rows() >= detail::kLapackFromOrder && detail::LapackEigenvectors(A, lambda, V, W)) return true;
    Eigen::EigenSolver<MatrixXd> es(A, /*computeEigenvectors=*/true);
    if (es.info() != Eigen::Success) return false;
    lambda = es.eigenvalues();
    V = es.eigenvectors();
    W = V.partialPivLu().inverse();
    return true;
  }
  /// Whether another computed eigenvalue lies within 1e-6 (relative) of lambda(i): one
  /// eigenvector then need not span the eigenspace, and the full PBH test is needed.
  bool Multiple(Eigen::Index i) const {
    for (Eigen::Index j = 0; j < lambda.size(); ++j)
      if (j != i && std::abs(lambda(j) - lambda(i)) <= 1e-6 * std::max(1.0, std::abs(lambda(i)))) return true;
    return false;
  }
  /// lambda(i)'s first-order rounding radius kappa eps ||A||_F (infinite for a defective one).
  double Radius(Eigen::Index i) const {
    const double kappa = V.col(i).norm() * W.row(i).norm();
    return std::isfinite(kappa) ? kappa * std::numeric_limits<double>::epsilon() * a_norm
                                : std::numeric_limits<double>::infinity();
  }
};

// PBH measures sigma_min([M - sI, C]) of one Diagnose() call, each SVD kept: the measure moves by
// at most |s - s'| when s does (Weyl), so a value computed at s' that exceeds the tolerance by
// more than that settles s too. A defective A has clusters of computed eigenvalues (an 85-fold -1
// of a bidiagonal A comes out on a circle of radius eps^(1/85) around it), and one SVD then
// serves the whole cluster (scenario-hang-10: 6 s of SVDs before).
class PbhMeasures {
 public:
  /// unit: PbhMeasure's scale sqrt(2) ||A||; C is scaled to ||A|| / ||C|| so that the measure does
  /// not change when B (or Q) is (with ||[A, B]|| instead, a column of A of size 1e12 made any B
  /// look like zero).
  explicit PbhMeasures(double a_scale) : a_scale_(a_scale), unit_(std::sqrt(2.0) * a_scale) {}

  /// The measure at s, or a lower bound on it above kUncontrollable from a known value nearby;
  /// *upper (if not null) gets an upper bound, for the hint (the same Weyl argument the other way).
  double At(const MatrixXd& M, const MatrixXd& C, double c_norm, Cplx s, double* upper = nullptr) {
    if (upper != nullptr) *upper = 0.0;
    if (!(c_norm > 0.0)) return 0.0;
    for (const Known& k : known_)
      if (k.M == &M && k.value - std::abs(s - k.s) / unit_ > kUncontrollable) {
        if (upper != nullptr) *upper = k.value + std::abs(s - k.s) / unit_;
        return k.value - std::abs(s - k.s) / unit_;
      }
    const double value = PbhMeasure(M, C * (a_scale_ / c_norm), s, unit_);
    known_.push_back({&M, s, value});
    if (upper != nullptr) *upper = value;
    return value;
  }

 private:
  struct Known {
    const MatrixXd* M;
    Cplx s;
    double value;
  };
  std::vector<Known> known_;
  double a_scale_, unit_;
};

// The controllability half of DiagnoseUncached(): a mode with Re >= 0 (within its rounding radius)
// proven uncontrollable, or else the hint naming the one nearest to uncontrollable (within
// kNearlyUncontrollable). The left eigenvector y of s gives sigma_min([A - sI, B]) <=
// ||y [A - sI, B]|| / ||y||, so a small coupling ||y B|| / (||y|| ||B||) proves it when y's own
// residual is accurate; the full PBH value is computed only for a multiple or defective mode.
Diagnosis UncontrollableMode(const MatrixXd& A, const MatrixXd& B, const Modes& modes, PbhMeasures& pbh) {
  constexpr double tol = kUncontrollable, inf = std::numeric_limits<double>::infinity();
  const double b_norm = B.norm();
  const double a_scale = std::max(modes.a_norm, std::numeric_limits<double>::min());
  const Eigen::MatrixXcd Ac = A.cast<Cplx>(), Bc = B.cast<Cplx>();
  double nearest = inf;  // the smallest distance to uncontrollability not proven, for the hint
  Cplx nearest_mode;
  for (Eigen::Index i = 0; i < modes.lambda.size(); ++i) {
    const Cplx s = modes.lambda(i);
    if (s.real() < -modes.Radius(i)) continue;
    // proof: a value <= tol proves the mode uncontrollable; delta: a relative distance to
    // uncontrollability the mode is known to be within (an upper bound), for the hint.
    double proof = b_norm > 0.0 ? inf : 0.0, delta = proof;
    const Eigen::RowVectorXcd y = modes.W.row(i);
    const double yn = y.norm();
    if (proof > 0.0 && std::isfinite(yn) && yn > 0.0) {
      const double coupling = (y * Bc).norm() / (yn * b_norm);
      const double accuracy = (y * Ac - s * y).norm() / (yn * a_scale);  // y's own residual
      if (accuracy <= std::sqrt(tol)) {
        proof = coupling;
        // A and B changed by these relative amounts make the mode exactly uncontrollable.
        delta = std::max(coupling, accuracy);
      }
    }
    if (proof > tol && (modes.Multiple(i) || !std::isfinite(yn))) {
      double upper = inf;
      proof = std::min(proof, pbh.At(A, B, b_norm, s, &upper));
      delta = std::min(delta, upper);
    }
    if (proof <= tol) {
      const std::string within = !(b_norm > 0.0) ? " (B = 0)"
                                 : proof > 0.0   ? " (to within " + ShowNumber(proof) + " relative)"
                                                 : "";
      return {true, CareStatus::kNotStabilizable,
              "care: (A, B) is not stabilizable: the mode " + ShowMode(s) + " with Re >= 0 is uncontrollable" + within,
              {}};
    }
    if (delta <= kNearlyUncontrollable && delta < nearest) {
      nearest = delta;
      nearest_mode = s;
    }
  }
  Diagnosis out;
  if (nearest <= kNearlyUncontrollable)
    out.hint = "care: (A, B) is nearly not stabilizable: the mode " + ShowMode(nearest_mode) +
               " with Re >= 0 is uncontrollable to within " + ShowNumber(nearest) +
               " relative (a stabilizing P grows as the inverse square of that)";
  return out;
}

// The observability half: a mode on the imaginary axis (within its rounding radius) that Q does
// not see, by its right eigenvector, or by PBH on [A - sI; Q] for a multiple mode.
bool UnobservableAxisMode(const MatrixXd& A, const MatrixXd& Q, const Modes& modes, PbhMeasures& pbh, Cplx& mode) {
  constexpr double tol = kUncontrollable;
  const double q_norm = Q.norm();
  const double a_scale = std::max(modes.a_norm, std::numeric_limits<double>::min());
  const Eigen::MatrixXcd Ac = A.cast<Cplx>(), Qc = Q.cast<Cplx>();
  const MatrixXd At = A.transpose();
  for (Eigen::Index i = 0; i < modes.lambda.size(); ++i) {
    const Cplx s = modes.lambda(i);
    if (std::abs(s.real()) > modes.Radius(i)) continue;
    bool unobservable = !(q_norm > 0.0);
    const Eigen::VectorXcd x = modes.V.col(i);
    const double xn = x.norm();
    if (!unobservable && xn > 0.0)
      unobservable = (Qc * x).norm() <= tol * xn * q_norm && (Ac * x - s * x).norm() <= std::sqrt(tol) * xn * a_scale;
    // PBH for observability: [A - sI; Q] loses rank (the transpose of the controllability test).
    if (!unobservable && modes.Multiple(i)) unobservable = pbh.At(At, Q, q_norm, std::conj(s)) <= tol;
    if (unobservable) {
      mode = s;
      return true;
    }
  }
  return false;
}

// Names the structural reason why no stabilizing solution exists, when there is one: an
// uncontrollable mode with Re >= 0, or an unobservable mode on the imaginary axis. "Re >= 0" and
// "on the axis" are taken within each eigenvalue's rounding radius kappa(s) eps ||A||_F, not
// relative to ||A|| (a stiff A with ||A|| = 1e11 has well-determined stable modes at -10). The
// tests use the eigenvectors; the full PBH singular value is computed only for a multiple
// eigenvalue, where one eigenvector does not span the eigenspace. O(n^3) in all (the SVD for
// every mode made n = 200 take minutes). A diagnosis is given only where proven; otherwise the
// method's own message stands.
Diagnosis DiagnoseUncached(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q) {
  if (A.rows() == 0 || !A.allFinite()) return {};
  Modes modes;
  if (!modes.Compute(A)) return {};
  PbhMeasures pbh(std::max(modes.a_norm, std::numeric_limits<double>::min()));
  Diagnosis out = UncontrollableMode(A, B, modes, pbh);
  if (out.found) return out;
  Cplx s;
  if (UnobservableAxisMode(A, Q, modes, pbh, s))
    return {true, CareStatus::kNotDetectable,
            "care: (Q, A) is not detectable: the mode " + ShowMode(s) + " on the imaginary axis is unobservable",
            {}};
  return out;
}

// Diagnose() is asked once per failing method and scale of one SolveCare call (up to six times
// for the same problem): the last problem's answer is kept per thread, compared by value.
Diagnosis Diagnose(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q) {
  struct Last {
    MatrixXd A, B, Q;
    Diagnosis d;
    bool valid = false;
  };
  thread_local Last last;
  const auto same = [](const MatrixXd& x, const MatrixXd& y) {
    return x.rows() == y.rows() && x.cols() == y.cols() && std::equal(x.data(), x.data() + x.size(), y.data());
  };
  if (last.valid && same(last.A, A) && same(last.B, B) && same(last.Q, Q)) return last.d;
  last.d = DiagnoseUncached(A, B, Q);
  last.A = A;
  last.B = B;
  last.Q = Q;
  last.valid = true;
  return last.d;
}

// A method's failure message ("care: ...") after the diagnosis's hint, when it has one.
std::string WithHint(const Diagnosis& d, const std::string& message) {
  if (d.hint.empty()) return message;
  return d.hint + "; " + (message.rfind("care: ", 0) == 0 ? message.substr(6) : message);
}

}  // namespace

double CareResidual(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R,
                    const MatrixXd& P) {
  detail::CheckCareArguments(A, B, Q, R);
  detail::CheckSquare("P", P, A.rows());
  Eigen::LLT<MatrixXd> r_chol(R);
  if (r_chol.info() != Eigen::Success)
    throw std::invalid_argument("CareResidual: R must be positive definite, got R = " + detail::Show(R));
  return detail::EvaluateResidual(A, B, Q, R, r_chol, P).relative;
}

namespace {

// What the two subspace methods hand to Finish(): a basis [U11; U21] of the stable invariant
// (Schur) or deflating (pencil) subspace of the equation scaled by s, and its eigenvalues.
struct StableBasis {
  MatrixXd U11, U21;
  std::vector<Cplx> eigenvalues;  ///< all 2n finite ones, for the count and the axis diagnosis
  double axis = 0.0;              ///< |Re| <= axis counts as on the imaginary axis
  std::string failure;            ///< non-empty: the decomposition itself failed (QZ did not converge)
};

// The residual of a candidate P with K = R^-1 B'P and the residual matrix: through G, or with
// accurate = true (R ill-conditioned) by detail::EvaluateResidual, which never forms G. Finish()
// and the Newton refinement evaluate every candidate so.
struct ResidualOf {
  const MatrixXd &A, &B, &Q, &R, &G;
  const Eigen::LLT<MatrixXd>& r_chol;
  bool accurate;

  double operator()(const MatrixXd& P, MatrixXd& K, MatrixXd& res) const {
    if (accurate) {
      detail::AccurateResidual e = detail::EvaluateResidual(A, B, Q, R, r_chol, P);
      K = std::move(e.K);
      res = std::move(e.residual);
      return e.relative;
    }
    K = r_chol.solve(B.transpose() * P);
    return detail::RelativeResidual(A, G, Q, P, &res);
  }
};

// A failure of a subspace method: the structural reason when Diagnose() proves one, else the
// method's status and message (after the diagnosis's hint). P and K are left as they are.
CareResult& Fail(CareResult& result, const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, CareStatus status,
                 const std::string& message) {
  const Diagnosis d = Diagnose(A, B, Q);
  if (d.found) {
    result.status = d.status;
    result.message = d.message;
  } else {
    result.status = status;
    result.message = WithHint(d, message);
  }
  return result;
}

// Only the count of stable eigenvalues decides whether to go on: eigenvalues close to the axis
// (CAREX 2.5, Re = +-1e-10) still give a stabilizing solution, which the closed-loop check and
// the residual then verify. The axis tolerance only names the failure when there is one.
struct SpectrumCount {
  int stable = 0, axis = 0;
};
SpectrumCount CountSpectrum(const StableBasis& basis) {
  SpectrumCount c;
  for (const auto& ev : basis.eigenvalues) {
    if (std::abs(ev.real()) <= basis.axis) ++c.axis;
    if (ev.real() < 0.0) ++c.stable;
  }
  return c;
}

// P = s X with X = U21 U11^-1, solved from U11' X' = U21' and symmetrized, and rcond(U11) into
// result; false (P not formed) when U11 is singular to working precision (rcond < min_rcond).
bool SubspaceSolution(const StableBasis& basis, double s, const CareOptions& options, CareResult& result) {
  Eigen::PartialPivLU<MatrixXd> lu(basis.U11.transpose());
  result.rcond = lu.rcond();
  if (!(result.rcond >= options.min_rcond)) return false;
  MatrixXd X = lu.solve(basis.U21.transpose()).transpose();
  X = 0.5 * (X + X.transpose()).eval();
  result.P = s * X;
  return true;
}

// Newton steps from the subspace solution: (A - BK)' D + D (A - BK) + Res(P) = 0, P <- P + D,
// while the residual is above refine_above. Converges quadratically and repairs the accuracy lost
// in ill-conditioned bases; a step is kept only if it lowers the residual. Sets P, K, residual and
// refinement_steps.
//
// From order kLapackLyapunovFromOrder on, the Schur form of the closed loop is kept and reused
// (chord steps: the Lyapunov operator of an earlier closed loop, which converges linearly at a
// rate of the change in A - BK since, tiny once P is close), and refactored at the current P
// (an exact Newton step) whenever a chord step fails to gain a factor 10. The Schur form is
// most of a step's cost: CAREX #20 (n = 421) took three exact steps.
void Refine(const ResidualOf& evaluate, const CareOptions& options, CareResult& result) {
  const MatrixXd &A = evaluate.A, &B = evaluate.B;
  MatrixXd K, res;
  result.residual = evaluate(result.P, K, res);
  const bool chord = A.rows() >= detail::kLapackLyapunovFromOrder;
  detail::LapackLyapunovFactor closed_loop;
  for (int it = 0; it < options.max_refinement_steps && result.residual > options.refine_above; ++it) {
    MatrixXd D;
    bool exact = true;
    if (chord) {
      exact = !closed_loop.Ready();
      if (exact && !closed_loop.Factor(A - B * K)) break;
      closed_loop.Solve(res, D);
    } else {
      D = SolveLyapunov(A - B * K, res);
    }
    // A chord step that fails, or gains less than the factor 10 that tells the rounding floor
    // from a stale factorization, is followed by an exact step.
    auto retry_exact = [&] {
      if (exact) return false;
      closed_loop.Reset();
      return true;
    };
    if (!D.allFinite()) {
      if (retry_exact()) continue;
      break;
    }
    D = 0.5 * (D + D.transpose()).eval();
    const MatrixXd P_new = result.P + D;
    MatrixXd K_new, res_new;
    const double r_new = evaluate(P_new, K_new, res_new);
    if (!(r_new < result.residual)) {
      if (retry_exact()) continue;
      break;
    }
    const bool stalling = r_new > 0.5 * result.residual;  // at the rounding floor: stop
    const bool slow_chord = !exact && r_new > 0.1 * result.residual;
    result.P = P_new;
    result.residual = r_new;
    K = std::move(K_new);
    res = std::move(res_new);
    ++result.refinement_steps;
    if (slow_chord && retry_exact()) continue;
    if (stalling) break;
  }
  result.K = std::move(K);
}

// The refined P's verdict: a closed loop stable by more than stability_margin ||A - BK||_F, and
// a residual within residual_tolerance. A failure keeps P and K for inspection (the status says
// they are not to be used); n_axis and axis name eigenvalues near the axis in its message.
void Verdict(CareResult& result, const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const CareOptions& options,
             int n_axis, double axis) {
  const MatrixXd Acl = A - B * result.K;
  result.closed_loop_abscissa = SpectralAbscissa(Acl);
  const double margin = options.stability_margin * Acl.norm();
  if (!std::isfinite(result.residual) || !(result.closed_loop_abscissa < -margin)) {
    std::ostringstream os;
    os << "care: no stabilizing solution: max Re eig(A - BK) = " << result.closed_loop_abscissa;
    if (result.closed_loop_abscissa < 0.0)
      os << ", not below -" << options.stability_margin << " ||A - BK||_F = " << -margin
         << " (stable only to rounding)";
    if (n_axis > 0) os << "; " << n_axis << " eigenvalue(s) with |Re| <= " << axis;
    Fail(result, A, B, Q, n_axis > 0 ? CareStatus::kImaginaryAxisEigenvalues : CareStatus::kNoStabilizingSolution,
         os.str());
    return;
  }
  if (result.residual > options.residual_tolerance) {
    std::ostringstream os;
    os << "care: relative residual " << result.residual << " exceeds the tolerance "
       << options.residual_tolerance;
    result.status = CareStatus::kResidualTooLarge;
    result.message = os.str();
    return;
  }
  result.status = CareStatus::kSolved;
}

// From the basis to a checked result: the count of stable eigenvalues, X = U21 U11^-1 with the
// conditioning of U11, Newton refinement, K, the closed-loop check and the residual. With
// accurate = true (R ill-conditioned) the residual, K and the refinement use
// detail::EvaluateResidual instead of G = B R^-1 B'.
CareResult Finish(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R, const MatrixXd& G,
                  const Eigen::LLT<MatrixXd>& r_chol, const CareOptions& options, double s, const StableBasis& basis,
                  bool accurate, CareMethod method) {
  const Eigen::Index n = A.rows();
  CareResult result;
  result.method = method;
  const bool pencil = method == CareMethod::kPencil;
  const SpectrumCount count = CountSpectrum(basis);
  if (!basis.failure.empty()) return Fail(result, A, B, Q, CareStatus::kIllConditioned, basis.failure);
  if (count.stable != n) {
    std::ostringstream os;
    os << "care: the " << (pencil ? "extended pencil" : "Hamiltonian") << " has " << count.axis
       << " eigenvalue(s) on the imaginary axis (|Re| <= " << basis.axis << ") and " << count.stable
       << " stable of the " << n << " needed";
    return Fail(result, A, B, Q, CareStatus::kImaginaryAxisEigenvalues, os.str());
  }
  if (!SubspaceSolution(basis, s, options, result)) {
    std::ostringstream os;
    os << "care: the basis of the stable " << (pencil ? "deflating" : "invariant")
       << " subspace is singular to working precision (rcond(U11) = " << result.rcond << " < "
       << options.min_rcond << ")";
    return Fail(result, A, B, Q, CareStatus::kIllConditioned, os.str());
  }
  Refine(ResidualOf{A, B, Q, R, G, r_chol, accurate}, options, result);
  Verdict(result, A, B, Q, options, count.axis, basis.axis);
  return result;
}

// The Schur method with the equation scaled by s: P = s X where X solves it with Q/s and s G.
CareResult SolveSchurScaled(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R,
                            const MatrixXd& G, const Eigen::LLT<MatrixXd>& r_chol, const CareOptions& options,
                            double s, bool accurate) {
  const Eigen::Index n = A.rows();
  MatrixXd H(2 * n, 2 * n);
  H.topLeftCorner(n, n) = A;
  H.topRightCorner(n, n) = -s * G;
  H.bottomLeftCorner(n, n) = -Q / s;
  H.bottomRightCorner(n, n) = -A.transpose();

  detail::OrderedSchur schur = detail::StableFirstSchur(H);
  StableBasis basis;
  basis.axis = options.imaginary_axis_tolerance * std::max(1.0, H.cwiseAbs().colwise().sum().maxCoeff());
  if (!schur.converged) {
    basis.failure = "care: the ordered Schur form of the Hamiltonian failed (LAPACK dgees: no convergence, or an "
                    "ill-conditioned reordering)";
    return Finish(A, B, Q, R, G, r_chol, options, s, basis, accurate, CareMethod::kSchur);
  }
  basis.eigenvalues = std::move(schur.eigenvalues);
  basis.U11 = schur.U.topLeftCorner(n, n);
  basis.U21 = schur.U.bottomLeftCorner(n, n);
  return Finish(A, B, Q, R, G, r_chol, options, s, basis, accurate, CareMethod::kSchur);
}

// The extended pencil (as SLICOT's SB02OD with JOBB = 'B', L = 0): with P = s X,
//
//   [ A     0    B  ]            [ I 0 0 ]
//   [ -Q/s  -A'  0  ]  - lambda  [ 0 I 0 ]
//   [ 0     B'   R/s]            [ 0 0 0 ]
//
// R enters as it is, never inverted. A QR factorization of the last block column [B; 0; R/s]
// compresses it to a 2n x 2n pencil with the same finite eigenvalues, whose ordered generalized
// Schur form gives the stable deflating subspace [U11; U21], and X = U21 U11^-1.
CareResult SolvePencilScaled(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R,
                             const MatrixXd& G, const Eigen::LLT<MatrixXd>& r_chol, const CareOptions& options,
                             double s, bool accurate) {
  const Eigen::Index n = A.rows(), m = B.cols(), N = 2 * n + m;
  MatrixXd L = MatrixXd::Zero(N, 2 * n);
  L.topLeftCorner(n, n) = A;
  L.block(n, 0, n, n) = -Q / s;
  L.block(n, n, n, n) = -A.transpose();
  L.bottomRightCorner(m, n) = B.transpose();
  MatrixXd W = MatrixXd::Zero(N, m);
  W.topRows(n) = B;
  W.bottomRows(m) = R / s;
  Eigen::HouseholderQR<MatrixXd> qr(W);
  // Rows m.. of Qw' annihilate W; applied to the first 2n columns of both pencil matrices.
  const MatrixXd Qt = qr.householderQ().transpose() * MatrixXd::Identity(N, N);
  const MatrixXd Ar = Qt.bottomRows(2 * n) * L;
  const MatrixXd Er = Qt.bottomRows(2 * n).leftCols(2 * n);

  detail::OrderedQz qz = detail::StableFirstQz(Ar, Er);
  StableBasis basis;
  // The axis tolerance is relative to the size of the finite eigenvalues' pencil, ||Ar|| / ||Er||
  // with ||Er|| <= 1 (rows of an orthogonal matrix).
  basis.axis = options.imaginary_axis_tolerance * std::max(1.0, Ar.cwiseAbs().colwise().sum().maxCoeff());
  if (qz.converged) {
    basis.eigenvalues = std::move(qz.eigenvalues);
    basis.U11 = qz.Z.topLeftCorner(n, n);
    basis.U21 = qz.Z.block(n, 0, n, n);
    return Finish(A, B, Q, R, G, r_chol, options, s, basis, accurate, CareMethod::kPencil);
  }
  // dgges fails when its QZ iteration does not converge or dtgsen refuses an ill-conditioned
  // swap (Eigen's QZ, used below order 64 until issue 24, stalled on pencils with two close pairs
  // of complex eigenvalues: CAREX 2.5 near eps = 0, SciPy's CAREX #9). Where Er is well
  // conditioned, the stable deflating subspace of (Ar, Er) is the stable invariant subspace of
  // Er^-1 Ar, which the real Schur form gives; Newton's refinement in Finish() then repairs what
  // the condition of Er costs.
  const Eigen::PartialPivLU<MatrixXd> lu_e(Er);
  detail::OrderedSchur schur;
  if (lu_e.rcond() >= 1e-8) schur = detail::StableFirstSchur(lu_e.solve(Ar));
  if (!schur.converged || schur.U.size() == 0) {
    basis.failure = "care: the ordered QZ form of the extended pencil failed (LAPACK dgges: no convergence, or an "
                    "ill-conditioned reordering)";
    return Finish(A, B, Q, R, G, r_chol, options, s, basis, accurate, CareMethod::kPencil);
  }
  basis.eigenvalues = std::move(schur.eigenvalues);
  basis.U11 = schur.U.topLeftCorner(n, n);
  basis.U21 = schur.U.bottomLeftCorner(n, n);
  return Finish(A, B, Q, R, G, r_chol, options, s, basis, accurate, CareMethod::kPencil);
}

// The scale factors to try, in order. s = 1 first: with it the forward error against BB01AD's
// exact X is within 10x SB02MD's on every CAREX case (tests/linalg/carex_test.cpp), while
// s = sqrt(||Q|| / ||G||), which balances the Hamiltonian's off-diagonal blocks, gave CAREX 2.4
// (Q = eps^2 I) a residual as small but a forward error 1400x SB02MD's (7.3e-13 against 5.1e-16
// at eps = 1e-4). That balancing, and SLICOT SB02MD's choice with SCAL = 'G', s = ||Q||_1 /
// ||G||_1 when ||Q||_1 > ||G||_1 (CAREX 2.1, eps = 1e-14), are tried when s = 1 fails, so a
// failure status means that no scaling gave an acceptable solution.
std::vector<double> ScaleFactors(const MatrixXd& Q, const MatrixXd& G, const CareOptions& options) {
  std::vector<double> out;
  auto add = [&](double v) {
    if (std::isfinite(v) && v > 0.0 && std::find(out.begin(), out.end(), v) == out.end()) out.push_back(v);
  };
  const double qf = Q.norm(), gf = G.norm();
  const double q1 = Q.cwiseAbs().colwise().sum().maxCoeff(), g1 = G.cwiseAbs().colwise().sum().maxCoeff();
  add(1.0);
  if (options.scale && qf > 0.0 && gf > 0.0) add(std::sqrt(qf / gf));
  if (options.scale && g1 > 0.0 && q1 > g1) add(q1 / g1);
  return out;
}

// A Schur failure, at every scale, for a basis so ill-conditioned (rcond(U11) 1000 times below
// min_rcond) that another orthonormal basis of the same subspace cannot be accepted. (Another
// scale can rescue such a basis, CAREX 2.1 at eps = 1e-8: the rounding in the computed subspace
// depends on it; another method for the same subspace cannot.)
bool BasisBeyondRescue(const CareResult& r, const CareOptions& options) {
  return r.status == CareStatus::kIllConditioned && r.rcond > 0.0 && r.rcond * 1e3 < options.min_rcond;
}

// ScaleCannotRescue: the scale s < 1 is not tried after a basis beyond rescue at s = 1. With P = s X,
// the subspace is span [I; P/s], whose orthonormal basis has U11 = (I + X'X)^(-1/2), so
// rcond(U11) = sqrt((s^2 + sigma_min(P)^2) / (s^2 + sigma_max(P)^2)): nondecreasing in s. A smaller
// scale gives a worse-conditioned basis of the same subspace (CAREX 2.1 is rescued by s > 1, as
// that formula says; the reproducer care-hang-02, n = 1000, spent half its time on s = 0.27).

using SubspaceMethod = CareResult (*)(const MatrixXd&, const MatrixXd&, const MatrixXd&, const MatrixXd&,
                                       const MatrixXd&, const Eigen::LLT<MatrixXd>&, const CareOptions&, double,
                                       bool);

// The largest order at which an ill-conditioned basis gets the rescue scale: one more ordered
// Schur form, a few milliseconds up to here (the SDRE scenarios' max_states), but seconds at the
// n = 500 and n = 1000 reproducers, whose bases are singular for SB02MD too (care-hang-02, -03).
constexpr Eigen::Index kRescueMaxOrder = 100;

// A nearly uncontrollable unstable mode (A = diag(1, -1), B = [eps; 1]) makes ||P|| grow as
// 1/eps^2, and at s = 1 the basis of span [I; P] is singular to working precision:
// rcond(U11) = sqrt((1 + sigma_min(P)^2) / (1 + sigma_max(P)^2)) ~ 1 / ||P|| (ScaleCannotRescue's
// formula) is below min_rcond from eps ~ 1e-7 on. The same formula at s = 1 / rcond(U11) ~ ||P||
// gives rcond ~ 0.7: the subspace is then represented well, and P = s X is certified as every
// solution is (closed loop, the Hamiltonian's axis test), with the residual of a closed form.
// A = diag(1, -1), B = [1e-7; 1] (rcond(U11) = 3.7e-15) is solved so (P to 1e-8 of an
// independent reference). A basis beyond rescue (BasisBeyondRescue: rcond 1000 times below
// min_rcond) is not tried: at eps = 1e-8 (rcond 3.6e-17) the scale gave P22 = 0 instead of 0.5 at
// a relative residual of 2.7e-9, within residual_tolerance, hence also the residual gate below.
CareResult RescueScale(SubspaceMethod method, const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q,
                       const MatrixXd& R, const MatrixXd& G, const Eigen::LLT<MatrixXd>& r_chol,
                       const CareOptions& options, bool accurate, CareResult first) {
  if (!options.scale || first.status != CareStatus::kIllConditioned || !(first.rcond > 0.0) ||
      !(first.rcond < options.min_rcond) || BasisBeyondRescue(first, options) || A.rows() > kRescueMaxOrder)
    return first;
  const double s = 1.0 / first.rcond;
  CareResult again = method(A, B, Q, R, G, r_chol, options, s, accurate);
  // The relative residual is normalized by terms of size ||P||^2 ||G||, so at such scales
  // residual_tolerance alone lets wrong solutions through (eps = 1e-8: P22 = 0 instead of 0.5 at
  // a residual of 2.7e-9); a rescued P must be a solution to rounding, as a closed form must.
  if (again.ok() && again.residual <= options.fast_path_residual) return again;
  std::ostringstream os;
  os << "; the scale " << s << " (1 / rcond(U11), the size of P) gives ";
  if (again.ok())
    os << "a relative residual of " << again.residual << ", above the " << options.fast_path_residual
       << " (fast_path_residual) a rescued basis must reach";
  else
    os << "no acceptable solution either (" << ToString(again.status) << ")";
  first.message += os.str();
  return first;
}

CareResult SolveLadder(SubspaceMethod method, const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q,
                       const MatrixXd& R, const MatrixXd& G, const Eigen::LLT<MatrixXd>& r_chol,
                       const CareOptions& options, bool accurate) {
  const std::vector<double> scales = ScaleFactors(Q, G, options);
  CareResult first = method(A, B, Q, R, G, r_chol, options, scales.front(), accurate);
  if (first.ok()) return first;
  const bool beyond = BasisBeyondRescue(first, options);
  for (std::size_t i = 1; i < scales.size(); ++i) {
    if (beyond && scales[i] < scales.front()) {  // ScaleCannotRescue
      std::ostringstream os;
      os << "; the scale " << scales[i] << " was not tried: below 1 it gives a worse-conditioned basis";
      first.message += os.str();
      continue;
    }
    CareResult again = method(A, B, Q, R, G, r_chol, options, scales[i], accurate);
    if (again.ok()) return again;
  }
  return RescueScale(method, A, B, Q, R, G, r_chol, options, accurate, std::move(first));
}

Eigen::LLT<MatrixXd> CheckedCholesky(const char* who, const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q,
                                     const MatrixXd& R, const CareOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument(std::string(who) + ": " + why);
  detail::CheckCareArguments(A, B, Q, R);
  Eigen::LLT<MatrixXd> r_chol(R);
  if (r_chol.info() != Eigen::Success)
    throw std::invalid_argument(std::string(who) + ": R must be positive definite, got R = " + detail::Show(R));
  return r_chol;
}

// A result from the lean 2 x 1 path (storage of r reused when its sizes fit: written through the
// data pointers, as the SDRE hot path calls this once per right-hand side).
void FillLean(CareResult& r, const detail::Lean2x1& lean) {
  r.status = CareStatus::kSolved;
  r.P.resize(2, 2);
  r.K.resize(1, 2);
  double* p = r.P.data();
  p[0] = lean.P(0, 0);
  p[1] = lean.P(1, 0);
  p[2] = lean.P(0, 1);
  p[3] = lean.P(1, 1);
  r.K.data()[0] = lean.K(0);
  r.K.data()[1] = lean.K(1);
  r.residual = lean.residual;
  r.closed_loop_abscissa = lean.abscissa;
  r.rcond = 1.0;  // no subspace basis was inverted
  r.refinement_steps = lean.steps;
  r.method = CareMethod::kClosedForm;
  if (!r.message.empty()) r.message.clear();
  if (!r.warning.empty()) r.warning.clear();
}

// Below this reciprocal condition number of R, G = B R^-1 B' is not accurate to rounding (its
// relative error grows as u / rcond(R)), so residuals, K and the refinement are evaluated with
// detail::EvaluateResidual instead, and the closed forms and Newton-Kleinman (which use G) are
// skipped.
constexpr double kAccurateResidualBelowRcond = 1e-2;

// rcond(R) by the Cholesky estimate; 1 for m = 1, where G = b b' / r is accurate.
double ConditionOfR(const MatrixXd& B, const Eigen::LLT<MatrixXd>& r_chol) {
  return B.cols() > 1 ? r_chol.rcond() : 1.0;
}

// G = B R^-1 B' is formed only where it is used: the 2 x 2 closed form builds its own.
// An ill-conditioned R (rcond below options.pencil_below_rcond) goes to the extended pencil, with
// the residual evaluated without G; otherwise the closed forms, then the Schur method, and the
// extended pencil when the Schur method finds no acceptable solution.
CareResult Dispatch(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R,
                    const MatrixXd* G_given, const Eigen::LLT<MatrixXd>& r_chol, const CareOptions& options) {
  MatrixXd G_formed;
  auto G = [&]() -> const MatrixXd& {
    if (G_given != nullptr) return *G_given;
    if (G_formed.size() == 0) G_formed = InputWeight(B, r_chol);
    return G_formed;
  };
  const double rcond_r = ConditionOfR(B, r_chol);
  const bool ill_r = rcond_r < options.pencil_below_rcond;
  const bool accurate = rcond_r < kAccurateResidualBelowRcond;
  if (options.method == CareMethod::kPencil || (options.method == CareMethod::kAuto && ill_r))
    return SolveLadder(&SolvePencilScaled, A, B, Q, R, G(), r_chol, options, accurate);
  if (options.method == CareMethod::kAuto || options.method == CareMethod::kClosedForm) {
    std::optional<CareResult> fast;
    if (!accurate && A.rows() == 1) fast = detail::SolveCareScalar(A(0, 0), G()(0, 0), Q(0, 0), B, r_chol, options);
    else if (A.rows() == 2 && B.cols() == 1) {
      detail::Lean2x1 lean;
      if (detail::SolveCare2x1Lean(A, B.col(0), Q, R(0, 0), options, lean)) {
        CareResult r;
        FillLean(r, lean);
        return r;
      }
      fast = detail::SolveCare2x1(A, B, Q, R(0, 0), options);
    }
    if (fast) return *std::move(fast);
  }
  CareResult schur = SolveLadder(&SolveSchurScaled, A, B, Q, R, G(), r_chol, options, accurate);
  if (schur.ok() || options.method == CareMethod::kSchur) return schur;
  // With R well conditioned (here) the pencil's stable deflating subspace is the Hamiltonian's
  // stable invariant subspace: the same U11 up to rounding, so a basis beyond rescue stays so.
  if (BasisBeyondRescue(schur, options)) {
    schur.message += "; the extended pencil was not tried: with R well conditioned its stable subspace is the same";
    return schur;
  }
  CareResult pencil = SolveLadder(&SolvePencilScaled, A, B, Q, R, G(), r_chol, options, accurate);
  if (pencil.ok()) return pencil;
  // A structural reason is the data's, not the method's: the pencil meets the same one.
  const bool structural =
      schur.status == CareStatus::kNotStabilizable || schur.status == CareStatus::kNotDetectable;
  if (!(structural && pencil.status == schur.status))
    schur.message += std::string("; the extended pencil gives no acceptable solution either (") +
                     ToString(pencil.status) + ")";
  return schur;
}

// Sets CareResult::warning for a solved equation with a barely stable closed loop.
void SetWarning(CareResult& r, const MatrixXd& A, const MatrixXd& B, const CareOptions& options) {
  if (!r.ok()) return;
  // ||A - BK||_F entry by entry: no temporaries on the fast paths' hot loop.
  double sq = 0.0;
  for (Eigen::Index j = 0; j < A.cols(); ++j)
    for (Eigen::Index i = 0; i < A.rows(); ++i) {
      double v = A(i, j);
      for (Eigen::Index k = 0; k < B.cols(); ++k) v -= B(i, k) * r.K(k, j);
      sq += v * v;
    }
  const double a = r.closed_loop_abscissa;  // < 0 for a solved equation
  if (!(a * a > options.warn_margin * options.warn_margin * sq)) {
    const double limit = options.warn_margin * std::sqrt(sq);
    std::ostringstream os;
    os << "care: small stability margin relative to the closed loop's size (max Re eig(A - BK) = "
       << r.closed_loop_abscissa << " > -" << options.warn_margin << " ||A - BK||_F = " << -limit
       << "): P is ill-conditioned, and near a boundary case the stabilizing solution may exist only by rounding";
    r.warning = os.str();
  }
}

// The Hamiltonian the rule looks at is scaled by the diagonal similarity diag(I, I / s) with
// s = sqrt(||Q||_F / ||G||_F), which equalizes its off-diagonal blocks (||sG|| = ||Q/s||); a
// balancing by single rows and columns cannot find that block scaling (CAREX 2.4 with Q = 1e-16 I).
// Its Frobenius norm is then sqrt(2 ||A||^2 + 2 ||Q|| ||G||).
double HamiltonianScale(double q_norm, double g_norm) {
  return q_norm > 0.0 && g_norm > 0.0 && std::isfinite(q_norm / g_norm) ? std::sqrt(q_norm / g_norm) : 1.0;
}

double ScaledHamiltonianNorm(double a_norm2, double q_norm, double g_norm) {
  const double s = HamiltonianScale(q_norm, g_norm);
  return std::sqrt(2.0 * a_norm2 + s * s * g_norm * g_norm + q_norm * q_norm / (s * s));
}

// Where the Hamiltonian's own test is open, the theorem of existence may still settle it from the
// data: a stabilizing solution exists when (A, B) is stabilizable, Q >= 0 and (Q, A) has no
// unobservable mode on the imaginary axis (Lancaster & Rodman 1995, Thm 9.1.2 and 9.2.2; Kucera
// 1972). Here the computed K is the witness of stabilizability (A - BK with every eigenvalue clear
// of the axis by its rounding radius), Q is positive semidefinite to the rounding of its
// eigenvalues (lambda_min >= -n eps ||Q||_F), and A has no eigenvalue within its rounding radius
// of the axis, which leaves no axis mode to observe. The Hamiltonian of CAREX #20 (n = 421, A
// stable) has its eigenvalue pair +-0.2286 with condition number 2.8e10, a rounding radius of 15,
// although A's eigenvalues (balanced) have condition numbers near 1 and lie 3e7 radii from the
// axis: the Hamiltonian alone cannot see what the data prove. CAREX #11 (Q indefinite), CAREX 2.5
// at eps = 0 and Drake's undetectable problem (A with eigenvalues on the axis) still go to the
// Hamiltonian's test.
bool ExistenceCertified(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const CareResult& r,
                        double factor) {
  const Eigen::Index n = A.rows();
  if (Q.size() > 0) {
    Eigen::SelfAdjointEigenSolver<MatrixXd> qs(Q, Eigen::EigenvaluesOnly);
    if (qs.info() != Eigen::Success) return false;
    const double floor = static_cast<double>(n) * std::numeric_limits<double>::epsilon() * Q.norm();
    if (!(qs.eigenvalues()(0) >= -floor)) return false;
  }
  const detail::AxisMargin a = detail::AxisMarginOf(A, factor);
  if (!a.decided || a.within) return false;
  const detail::AxisMargin f = detail::AxisMarginOf(A - B * r.K, factor);
  return f.decided && !f.within && f.eigenvalue.real() < 0.0 && r.closed_loop_abscissa < 0.0;
}

// CareOptions::axis_rounding_factor on a solved result. The Hamiltonian's spectrum is the closed
// loop's and its mirror image -conj; Smith's bound decides from it alone in most cases (the
// SDRE hot path computes nothing more); otherwise the condition numbers of the balanced
// Hamiltonian's eigenvalues decide. A refusal keeps P and K for inspection, as every failure
// with a formed solution does.
void RefuseWithinRounding(CareResult& r, const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& G,
                          const CareOptions& options) {
  if (ExistenceCertified(A, B, Q, r, options.axis_rounding_factor)) return;
  const Eigen::Index n = A.rows();
  const double s = HamiltonianScale(Q.norm(), G.norm());
  MatrixXd H(2 * n, 2 * n);
  H << A, -s * G, -Q / s, -A.transpose();
  const detail::AxisMargin m = detail::AxisMarginOf(H, options.axis_rounding_factor);
  if (!m.decided || !m.within) return;
  std::ostringstream os;
  os << "care: no stabilizing solution can be told apart from none in double precision: the Hamiltonian's eigenvalue "
     << ShowMode(m.eigenvalue) << " is within its rounding radius of the imaginary axis (|Re| <= "
     << options.axis_rounding_factor << " kappa eps ||H||_F = " << m.radius << ")";
  const Diagnosis d = Diagnose(A, B, Q);
  r.status = d.found ? d.status : CareStatus::kImaginaryAxisEigenvalues;
  r.message = d.found ? d.message + "; " + os.str().substr(6) : WithHint(d, os.str());
  r.warning.clear();
}

void CertifyGeneral(CareResult& r, const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& G,
                    const CareOptions& options) {
  if (!r.ok() || !(options.axis_rounding_factor > 0.0)) return;
  const Eigen::Index n = A.rows();
  // Smith's bound grows as t^(n - 1/2) with t >= 1 + departure^2 / ((2n - 1) delta^2): from the
  // LAPACK orders on it settles nothing but nearly normal closed loops, and the eigenvalues it
  // needs would be computed a second time by the existence certificate that follows.
  Eigen::VectorXcd lambda;
  if (n < detail::kLapackFromOrder && Eigenvalues(A - B * r.K, lambda)) {
    std::vector<Cplx> spectrum(2 * n);
    for (Eigen::Index i = 0; i < n; ++i) {
      spectrum[i] = lambda(i);
      spectrum[n + i] = -std::conj(lambda(i));
    }
    const double norm_h = ScaledHamiltonianNorm(A.squaredNorm(), Q.norm(), G.norm());
    if (detail::ClearOfAxisByBound(spectrum.data(), spectrum.size(), norm_h, options.axis_rounding_factor)) return;
  }
  RefuseWithinRounding(r, A, B, Q, G, options);
}

// The same for the lean 2 x 1 path: Smith's bound in closed form (detail::ClearOfAxis2x1, which
// the lean solve evaluated), the general test on the Hamiltonian only where that leaves it open.
void CertifyLean(CareResult& r, const detail::Lean2x1& lean, const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q,
                 const MatrixXd& R, const CareOptions& options) {
  if (!r.ok() || !(options.axis_rounding_factor > 0.0) || lean.clear_of_axis) return;
  const MatrixXd G = B * B.transpose() / R(0, 0);
  RefuseWithinRounding(r, A, B, Q, G, options);
}

}  // namespace

namespace {

// The inputs the lean 2 x 1 path takes without the general checks: the right sizes, finite, Q
// symmetric as CheckSymmetric() requires, r > 0. Anything else goes the general way, which
// throws the right message.
bool LeanInputs(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R) {
  if (A.rows() != 2 || A.cols() != 2 || B.rows() != 2 || B.cols() != 1 || Q.rows() != 2 || Q.cols() != 2 ||
      R.rows() != 1 || R.cols() != 1)
    return false;
  const double* a = A.data();
  const double* q = Q.data();
  // x * 0 is +-0 for a finite x and NaN for an infinite or NaN one: one comparison, no branches,
  // decides what eleven isfinite() calls did.
  const double zero = (a[0] * 0.0 + a[1] * 0.0) + (a[2] * 0.0 + a[3] * 0.0) + (B(0, 0) * 0.0 + B(1, 0) * 0.0) +
                      (q[0] * 0.0 + q[1] * 0.0) + (q[2] * 0.0 + q[3] * 0.0) + R(0, 0) * 0.0;
  if (!(zero == 0.0)) return false;
  if (!(R(0, 0) > 0.0)) return false;
  if (q[1] == q[2]) return true;  // exactly symmetric, as SDRE's Q(x) usually is
  const double qmax = std::max({1.0, std::abs(q[0]), std::abs(q[1]), std::abs(q[2]), std::abs(q[3])});
  return std::abs(q[1] - q[2]) <= 1e-12 * qmax;
}

// SetWarning() for a lean result, from the numbers the path computed: the message only when the
// margin is small (the test is inline, the message out of line).
[[gnu::noinline]] void SetLeanWarningMessage(CareResult& r, const detail::Lean2x1& lean, const CareOptions& options) {
  std::ostringstream os;
  os << "care: small stability margin relative to the closed loop's size (max Re eig(A - BK) = " << lean.abscissa
     << " > -" << options.warn_margin << " ||A - BK||_F = " << -options.warn_margin * std::sqrt(lean.closed_loop_norm2)
     << "): P is ill-conditioned, and near a boundary case the stabilizing solution may exist only by rounding";
  r.warning = os.str();
}

inline void SetLeanWarning(CareResult& r, const detail::Lean2x1& lean, const CareOptions& options) {
  if (lean.abscissa * lean.abscissa > options.warn_margin * options.warn_margin * lean.closed_loop_norm2) return;
  SetLeanWarningMessage(r, lean, options);
}

bool LeanMethod(const CareOptions& options) {
  return options.method == CareMethod::kAuto || options.method == CareMethod::kClosedForm;
}

}  // namespace

namespace {

// The balanced problem (T = diag(t): T^-1 A T, T^-1 B, T Q T) when it is taken.
struct Balanced {
  Eigen::VectorXd t;
  MatrixXd A, B, Q;
};

// CareOptions::balance: the powers of two t of detail::BalanceFrobenius on A, taken when the
// scaled Hamiltonian's Frobenius norm (ScaledHamiltonianNorm) at least halves.
bool StateBalancing(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const Eigen::LLT<MatrixXd>& r_chol,
                    Balanced& b) {
  if (A.rows() < 2) return false;
  b.t = detail::BalancingOf(A);
  if ((b.t.array() == 1.0).all()) return false;
  const Eigen::VectorXd ti = b.t.cwiseInverse();
  b.A = ti.asDiagonal() * A * b.t.asDiagonal();
  b.B = ti.asDiagonal() * B;
  b.Q = b.t.asDiagonal() * Q * b.t.asDiagonal();
  const double before = ScaledHamiltonianNorm(A.squaredNorm(), Q.norm(), InputWeight(B, r_chol).norm());
  const double after = ScaledHamiltonianNorm(b.A.squaredNorm(), b.Q.norm(), InputWeight(b.B, r_chol).norm());
  return std::isfinite(after) && after <= 0.5 * before;
}

// The general path after the checks: in balanced coordinates first where CareOptions::balance
// takes them, then in the original ones; the warning and the existence rule in either.
CareResult SolveGeneral(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R,
                        const Eigen::LLT<MatrixXd>& r_chol, const CareOptions& options) {
  if (options.balance) {
    Balanced b;
    if (StateBalancing(A, B, Q, r_chol, b)) {
      // P = T^-1 Pb T^-1, K = Kb T^-1 (exact: powers of two).
      CareResult rb = Dispatch(b.A, b.B, b.Q, R, nullptr, r_chol, options);
      SetWarning(rb, b.A, b.B, options);
      if (rb.ok()) CertifyGeneral(rb, b.A, b.B, b.Q, InputWeight(b.B, r_chol), options);
      if (rb.ok()) {
        const Eigen::VectorXd ti = b.t.cwiseInverse();
        rb.P = ti.asDiagonal() * rb.P * ti.asDiagonal();
        rb.K = rb.K * ti.asDiagonal();
        // As Finish() evaluates it: in twice the working precision only for an ill-conditioned R.
        rb.residual = ConditionOfR(B, r_chol) < kAccurateResidualBelowRcond
                          ? detail::EvaluateResidual(A, B, Q, R, r_chol, rb.P).relative
                          : detail::RelativeResidual(A, InputWeight(B, r_chol), Q, rb.P, nullptr);
        if (rb.residual <= options.residual_tolerance) return rb;
      }
    }
  }
  CareResult r = Dispatch(A, B, Q, R, nullptr, r_chol, options);
  SetWarning(r, A, B, options);
  if (r.ok()) CertifyGeneral(r, A, B, Q, InputWeight(B, r_chol), options);
  return r;
}

}  // namespace

CareResult SolveCare(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R,
                     const CareOptions& options) {
  // The paper's size first: no Cholesky object, no dispatch, when the lean path succeeds.
  if (LeanMethod(options) && LeanInputs(A, B, Q, R)) {
    std::string why;
    if (!options.IsValid(&why)) throw std::invalid_argument("SolveCare: " + why);
    detail::Lean2x1 lean;
    if (detail::SolveCare2x1Lean(A, B.col(0), Q, R(0, 0), options, lean)) {
      CareResult r;
      FillLean(r, lean);
      SetLeanWarning(r, lean, options);
      CertifyLean(r, lean, A, B, Q, R, options);
      return r;
    }
  }
  const Eigen::LLT<MatrixXd> r_chol = CheckedCholesky("SolveCare", A, B, Q, R, options);
  return SolveGeneral(A, B, Q, R, r_chol, options);
}

CareResult SolveCareNewton(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R,
                           const MatrixXd& P0, const CareOptions& options) {
  const Eigen::LLT<MatrixXd> r_chol = CheckedCholesky("SolveCareNewton", A, B, Q, R, options);
  detail::CheckSquare("SolveCareNewton: P0", P0, A.rows());
  detail::CheckFinite("SolveCareNewton: P0", P0);
  const MatrixXd G = InputWeight(B, r_chol);
  // Newton-Kleinman works with G, which is accurate only for a well-conditioned R.
  if (ConditionOfR(B, r_chol) >= kAccurateResidualBelowRcond)
    if (std::optional<CareResult> r = detail::NewtonKleinman(A, B, Q, G, r_chol, P0, options)) {
      SetWarning(*r, A, B, options);
      CertifyGeneral(*r, A, B, Q, G, options);
      return *std::move(r);
    }
  CareOptions fallback = options;
  if (fallback.method == CareMethod::kNewton) fallback.method = CareMethod::kAuto;
  return SolveGeneral(A, B, Q, R, r_chol, fallback);
}

std::string CareMethodNote(CareMethod requested, const CareResult& result, Eigen::Index n, Eigen::Index m) {
  if (requested == CareMethod::kAuto || requested == result.method) return {};
  const std::string used = std::string(": the result is from ") + ToString(result.method);
  switch (requested) {
    case CareMethod::kClosedForm:
      if (n > 2 || (n == 2 && m > 1))
        return "closed_form applies only to n = 1, or n = 2 with m = 1 (here n = " + std::to_string(n) +
               ", m = " + std::to_string(m) + ")" + used;
      return "closed_form's preconditions or accuracy checks do not hold for this problem (eigenvalues near the "
             "imaginary axis, (A, B) nearly uncontrollable, or R ill-conditioned)" + used;
    case CareMethod::kNewton:
      return "newton gave no acceptable solution from its warm start (A - BK not stabilizing, no convergence "
             "within max_newton_iterations, or R ill-conditioned)" + used;
    default:
      return std::string(ToString(requested)) + " was asked for" + used;
  }
}

CareSolver::CareSolver(Eigen::Index n, Eigen::Index m, const CareOptions& options)
    : n_(n), m_(m), options_(options) {
  if (n < 1 || m < 1)
    throw std::invalid_argument("CareSolver: n and m must be >= 1, got n = " + std::to_string(n) +
                                ", m = " + std::to_string(m));
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("CareSolver: " + why);
  result_.P = MatrixXd::Zero(n, n);
  result_.K = MatrixXd::Zero(m, n);
  lean_ = n == 2 && m == 1 && LeanMethod(options);
}

const CareResult& CareSolver::Solve(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R) {
  if (lean_ && LeanInputs(A, B, Q, R)) {
    const double* q = Q.data();
    const double r = R(0, 0);
    if (!(q[0] == lean_key_[0] && q[1] == lean_key_[1] && q[2] == lean_key_[2] && q[3] == lean_key_[3] &&
          r == lean_key_[4])) {
      lean_weights_ = detail::MakeLean2x1Weights(Eigen::Matrix2d(Q), r);
      std::copy(q, q + 4, lean_key_);
      lean_key_[4] = r;
    }
    detail::Lean2x1 lean;
    const Eigen::Matrix2d A2 = A;
    if (detail::SolveCare2x1Lean(A2, Eigen::Vector2d(B(0, 0), B(1, 0)), lean_weights_, options_, lean)) {
      FillLean(result_, lean);
      SetLeanWarning(result_, lean, options_);
      if (!lean.clear_of_axis) CertifyLean(result_, lean, A, B, Q, R, options_);
      return result_;
    }
  }
  result_ = SolveCare(A, B, Q, R, options_);
  return result_;
}

const CareResult& CareSolver::SolveFrom(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R,
                                        const MatrixXd& P0) {
  if (lean_) return Solve(A, B, Q, R);
  result_ = SolveCareNewton(A, B, Q, R, P0, options_);
  return result_;
}

}  // namespace sdre
