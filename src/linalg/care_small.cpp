#include "linalg/care_small.hpp"

#include <sdre/linalg/lyapunov.hpp>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <bit>
#include <cstdint>
#include <cmath>
#include <limits>
#include <optional>

namespace sdre::detail {
namespace {

using M2 = Eigen::Matrix2d;
using M4 = Eigen::Matrix4d;
using V4 = Eigen::Vector4d;

constexpr double kEps = std::numeric_limits<double>::epsilon();  // 2^-52

double Residual2(const M2& A, const M2& G, const M2& Q, const M2& P) {
  const M2 AtP = A.transpose() * P;
  const M2 PGP = P * G * P;
  const M2 res = AtP + AtP.transpose() - PGP + Q;
  const double scale = 2.0 * AtP.norm() + PGP.norm() + Q.norm();
  return scale > 0.0 ? res.norm() / scale : res.norm();
}

// Ac' X + X Ac + C = 0 for symmetric 2 x 2 X, as a 3 x 3 linear system in (x11, x12, x22).
bool Lyapunov2(const M2& Ac, const M2& C, M2& X) {
  const double a = Ac(0, 0), b = Ac(0, 1), c = Ac(1, 0), d = Ac(1, 1);
  Eigen::Matrix3d L;
  L << 2 * a, 2 * c, 0, b, a + d, c, 0, 2 * b, 2 * d;
  const Eigen::Vector3d rhs(-C(0, 0), -0.5 * (C(0, 1) + C(1, 0)), -C(1, 1));
  const Eigen::PartialPivLU<Eigen::Matrix3d> lu(L);
  const Eigen::Vector3d x = lu.solve(rhs);
  if (!x.allFinite()) return false;
  X << x(0), x(1), x(1), x(2);
  return true;
}

bool Hurwitz2(const M2& M) { return M.trace() < 0.0 && M.determinant() > 0.0; }

double Abscissa2(const M2& M) {
  const double tr = M.trace(), det = M.determinant();
  const double disc = 0.25 * tr * tr - det;
  return disc >= 0.0 ? 0.5 * tr + std::sqrt(disc) : 0.5 * tr;
}

}  // namespace

namespace {

// Error-free transformations: s + e = a + b exactly (Knuth), h + r = x * y exactly (with a fused
// multiply-add where the hardware has one, otherwise Dekker's splitting: no overflow below 1e290).
inline void TwoSum(double a, double b, double& s, double& e) {
  s = a + b;
  const double z = s - a;
  e = (a - (s - z)) + (b - z);
}

inline void TwoProduct(double x, double y, double& h, double& r) {
  h = x * y;
#ifdef FP_FAST_FMA
  r = std::fma(x, y, -h);
#else
  constexpr double kSplit = 134217729.0;  // 2^27 + 1
  const double cx = kSplit * x, cy = kSplit * y;
  const double xh = cx - (cx - x), xl = x - xh;
  const double yh = cy - (cy - y), yl = y - yh;
  r = ((xh * yh - h) + xh * yl + xl * yh) + xl * yl;
#endif
}

// Sum of x_i * y_i as if accumulated in twice the working precision (Dot2 of Ogita, Rump &
// Oishi), available rounded (Value) or as an unevaluated sum hi + lo (Split).
class Dot2 {
 public:
  void Add(double x, double y) {
    double h, r, q;
    TwoProduct(x, y, h, r);
    TwoSum(p_, h, p_, q);
    c_ += q + r;
  }
  void AddValue(double v) {
    double q;
    TwoSum(p_, v, p_, q);
    c_ += q;
  }
  double Value() const { return p_ + c_; }
  void Split(double& hi, double& lo) const { TwoSum(p_, c_, hi, lo); }

 private:
  double p_ = 0.0, c_ = 0.0;
};

}  // namespace

AccurateResidual EvaluateResidual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                                  const Eigen::MatrixXd& R, const Eigen::LLT<Eigen::MatrixXd>& r_chol,
                                  const Eigen::MatrixXd& P) {
  const Eigen::Index n = A.rows(), m = B.cols();
  AccurateResidual out;
  // Y = B'P as hi + lo: its rounding error, amplified by R^-1, would otherwise dominate.
  Eigen::MatrixXd Yh(m, n), Yl(m, n);
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index a = 0; a < m; ++a) {
      Dot2 d;
      for (Eigen::Index k = 0; k < n; ++k) d.Add(B(k, a), P(k, j));
      d.Split(Yh(a, j), Yl(a, j));
    }
  // K = R^-1 Y by Cholesky, refined with defects Y - R K summed in twice the precision; each step
  // gains a factor of about u / rcond(R), so R close to singular takes many. The last correction
  // is kept apart as Kl, so that K + Kl carries about twice the working precision: Y'K cancels
  // heavily when R^-1 is large.
  auto defect = [&](const Eigen::MatrixXd& K) {
    Eigen::MatrixXd d(m, n);
    for (Eigen::Index j = 0; j < n; ++j)
      for (Eigen::Index a = 0; a < m; ++a) {
        Dot2 s;
        s.AddValue(Yh(a, j));
        s.AddValue(Yl(a, j));
        for (Eigen::Index k = 0; k < m; ++k) s.Add(-R(a, k), K(k, j));
        d(a, j) = s.Value();
      }
    return d;
  };
  out.K = r_chol.solve(Yh);
  Eigen::MatrixXd Kl = r_chol.solve(defect(out.K));
  for (int it = 0; it < 30 && Kl.allFinite() && Kl.norm() > 1e-17 * out.K.norm(); ++it) {
    out.K += Kl;
    Kl = r_chol.solve(defect(out.K));
  }
  if (!Kl.allFinite()) Kl.setZero();
  // Each entry of A'P + PA - Y'K + Q as one compensated sum; the norms of the terms plainly.
  out.residual.resize(n, n);
  Eigen::MatrixXd PGP(n, n);
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < n; ++i) {
      Dot2 d, g;
      for (Eigen::Index k = 0; k < n; ++k) {
        d.Add(A(k, i), P(k, j));
        d.Add(P(i, k), A(k, j));
      }
      for (Eigen::Index a = 0; a < m; ++a) {
        g.Add(Yh(a, i), out.K(a, j));
        g.Add(Yh(a, i), Kl(a, j));
        g.Add(Yl(a, i), out.K(a, j));
      }
      double gh, gl;
      g.Split(gh, gl);
      d.AddValue(-gh);
      d.AddValue(-gl);
      d.AddValue(Q(i, j));
      out.residual(i, j) = d.Value();
      PGP(i, j) = gh;
    }
  out.residual = 0.5 * (out.residual + out.residual.transpose()).eval();
  const Eigen::MatrixXd AtP = A.transpose() * P;
  const double scale = 2.0 * AtP.norm() + PGP.norm() + Q.norm();
  out.relative = scale > 0.0 ? out.residual.norm() / scale : out.residual.norm();
  return out;
}

double RelativeResidual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G, const Eigen::MatrixXd& Q,
                        const Eigen::MatrixXd& P, Eigen::MatrixXd* residual) {
  const Eigen::MatrixXd AtP = A.transpose() * P;
  const Eigen::MatrixXd PGP = P * G * P;
  Eigen::MatrixXd res = AtP + AtP.transpose() - PGP + Q;
  const double scale = 2.0 * AtP.norm() + PGP.norm() + Q.norm();
  const double relative = scale > 0.0 ? res.norm() / scale : res.norm();
  if (residual != nullptr) *residual = std::move(res);
  return relative;
}

std::optional<CareResult> SolveCareScalar(double a, double g, double q, const Eigen::MatrixXd& B,
                                          const Eigen::LLT<Eigen::MatrixXd>& r_chol,
                                          const CareOptions& options) {
  // Stabilizing root of g p^2 - 2 a p - q = 0: a - g p = -sqrt(a^2 + g q) < 0. Written without
  // cancellation for either sign of a.
  const double disc = a * a + g * q;
  if (!(disc > 0.0)) return std::nullopt;
  const double root = std::sqrt(disc);
  double p;
  if (a <= 0.0) {
    p = q / (root - a);
  } else {
    if (!(g > 0.0)) return std::nullopt;
    p = (a + root) / g;
  }
  if (!std::isfinite(p)) return std::nullopt;
  CareResult r;
  r.P = Eigen::MatrixXd::Constant(1, 1, p);
  r.K = r_chol.solve(B.transpose() * r.P);
  const double res = 2.0 * a * p - g * p * p + q;
  const double scale = 2.0 * std::abs(a * p) + std::abs(g * p * p) + std::abs(q);
  r.residual = scale > 0.0 ? std::abs(res) / scale : std::abs(res);
  r.closed_loop_abscissa = a - g * p;
  r.rcond = 1.0;
  r.method = CareMethod::kClosedForm;
  if (!(r.closed_loop_abscissa < -options.stability_margin * std::abs(r.closed_loop_abscissa)) ||
      r.residual > options.fast_path_residual)
    return std::nullopt;
  r.status = CareStatus::kSolved;
  return r;
}

namespace {

// The lean path's data as scalars (Q symmetrized, ir = 1 / r): the SDRE hot path is a chain of
// square roots and divisions whose latency, not its flops, sets the time, so it is written out.
struct Scalars2x1 {
  double a11, a12, a21, a22, b1, b2, q11, q12, q22, r, ir;
};

// The gain K = [k1, k2] a step starts from.
struct Gain2 {
  double k1 = 0.0, k2 = 0.0;
};

// Ackermann's gain for the optimal closed-loop polynomial s^2 + c1 s + c0; nothing when the
// Hamiltonian has eigenvalues near the imaginary axis or (A, b) is nearly uncontrollable.
std::optional<Gain2> OptimalPolynomialGain(const Scalars2x1& s) {
  const double a11 = s.a11, a12 = s.a12, a21 = s.a21, a22 = s.a22, b1 = s.b1, b2 = s.b2;
  const double q11 = s.q11, q12 = s.q12, q22 = s.q22, ir = s.ir;
  // The even characteristic polynomial s^4 + p2 s^2 + p0 of H = [[A, -G], [-Q, -A']], G = b b'/r:
  // p2 = -tr(H^2) / 2 = -(tr(A^2) + b'Qb / r), and, since H = [[A, 0], [-Q, -A']] minus a rank-one
  // term, the matrix determinant lemma in adjugate form gives p0 = det H = det(A)^2 + w'Qw / r with
  // w = adj(A) b (valid for singular A too).
  const double detA = a11 * a22 - a12 * a21;
  const double trA2 = a11 * a11 + 2.0 * a12 * a21 + a22 * a22;
  const double bQb = q11 * b1 * b1 + 2.0 * q12 * b1 * b2 + q22 * b2 * b2;
  const double w1 = a22 * b1 - a12 * b2, w2 = a11 * b2 - a21 * b1;
  const double wQw = q11 * w1 * w1 + 2.0 * q12 * w1 * w2 + q22 * w2 * w2;
  const double p2 = -(trA2 + bQb * ir);
  const double p0 = detA * detA + wQw * ir;
  // ||H||_1 as the scale of the margins, which are SolveCare2x1's: no eigenvalue near the
  // imaginary axis.
  const double g11 = b1 * b1 * ir, g12 = b1 * b2 * ir, g22 = b2 * b2 * ir;
  double h = std::abs(a11) + std::abs(a21) + std::abs(q11) + std::abs(q12);
  h = std::max(h, std::abs(a12) + std::abs(a22) + std::abs(q12) + std::abs(q22));
  h = std::max(h, std::abs(g11) + std::abs(g12) + std::abs(a11) + std::abs(a12));
  h = std::max(h, std::abs(g12) + std::abs(g22) + std::abs(a21) + std::abs(a22));
  h = std::max(h, 1e-300);
  if (!(p0 > 1e-12 * (h * h) * (h * h))) return std::nullopt;
  const double c0 = std::sqrt(p0);
  const double c1sq = 2.0 * c0 - p2;
  if (!(c1sq > 0.0)) return std::nullopt;
  const double c1 = std::sqrt(c1sq);
  // Ackermann: K0 = e2' [b, Ab]^-1 phi(A), phi(s) = s^2 + c1 s + c0. Refused when b and Ab are
  // nearly parallel (sin of their angle below 1e-6): the gain is then ill-determined.
  const double ab1 = a11 * b1 + a12 * b2, ab2 = a21 * b1 + a22 * b2;
  const double det_c = b1 * ab2 - b2 * ab1;
  if (!(det_c * det_c > 1e-12 * (b1 * b1 + b2 * b2) * (ab1 * ab1 + ab2 * ab2))) return std::nullopt;
  // phi(A) = A^2 + c1 A + c0 I.
  const double f11 = a11 * a11 + a12 * a21 + c1 * a11 + c0, f12 = a11 * a12 + a12 * a22 + c1 * a12;
  const double f21 = a21 * a11 + a22 * a21 + c1 * a21, f22 = a21 * a12 + a22 * a22 + c1 * a22 + c0;
  const double idc = 1.0 / det_c;
  return Gain2{(-b2 * f11 + b1 * f21) * idc, (-b2 * f12 + b1 * f22) * idc};
}

// Where the Kleinman steps end: the best P (p11, p12, p22), its residual and the gain b'P / r.
struct Kleinman2 {
  double p11 = 0.0, p12 = 0.0, p22 = 0.0;
  Gain2 k;
  double residual = std::numeric_limits<double>::infinity();
  int steps = 0;
};

// Kleinman steps from k: P evaluates K (A - bK stabilizing: its Lyapunov equation, in closed
// form), then K = b'P / r; at most three, each kept only when it lowers the residual, until the
// residual passes refine_above. K0 is exact up to rounding, so one step is usually the last.
Kleinman2 KleinmanSteps(const Scalars2x1& s, Gain2 k, double q_norm, double refine_above) {
  const double a11 = s.a11, a12 = s.a12, a21 = s.a21, a22 = s.a22, b1 = s.b1, b2 = s.b2;
  const double q11 = s.q11, q12 = s.q12, q22 = s.q22, r = s.r, ir = s.ir;
  Kleinman2 out;
  out.k = k;
  for (; out.steps < 3; ++out.steps) {
    const double k1 = out.k.k1, k2 = out.k.k2;
    // Ac = A - b K and C = Q + r K'K.
    const double c11 = a11 - b1 * k1, c12 = a12 - b1 * k2, c21 = a21 - b2 * k1, c22 = a22 - b2 * k2;
    const double t = c11 + c22, d = c11 * c22 - c12 * c21;
    if (!(t < 0.0 && d > 0.0)) break;
    const double s11 = q11 + r * k1 * k1, s12 = q12 + r * k1 * k2, s22 = q22 + r * k2 * k2;
    // Ac'X + X Ac + S = 0: X = -(d S + adj(Ac)' S adj(Ac)) / (2 t d), adj(Ac) = [[c22, -c12], [-c21, c11]].
    // adj' S adj, symmetric: with u = adj columns.
    const double m11 = c22 * (c22 * s11 - c21 * s12) - c21 * (c22 * s12 - c21 * s22);
    const double m12 = -c12 * (c22 * s11 - c21 * s12) + c11 * (c22 * s12 - c21 * s22);
    const double m22 = -c12 * (-c12 * s11 + c11 * s12) + c11 * (-c12 * s12 + c11 * s22);
    const double scale = -1.0 / (2.0 * t * d);
    const double x11 = (d * s11 + m11) * scale, x12 = (d * s12 + m12) * scale, x22 = (d * s22 + m22) * scale;
    // The relative residual of X, as Residual2: ||A'X + XA - X G X + Q||_F / (2 ||A'X||_F +
    // ||XGX||_F + ||Q||_F), with X G X = (Xb)(Xb)' / r of Frobenius norm ||Xb||^2 / r.
    const double at11 = a11 * x11 + a21 * x12, at12 = a11 * x12 + a21 * x22;  // A'X
    const double at21 = a12 * x11 + a22 * x12, at22 = a12 * x12 + a22 * x22;
    const double v1 = x11 * b1 + x12 * b2, v2 = x12 * b1 + x22 * b2;        // X b
    const double r11 = 2.0 * at11 - v1 * v1 * ir + q11;
    const double r12 = at12 + at21 - v1 * v2 * ir + q12;
    const double r22 = 2.0 * at22 - v2 * v2 * ir + q22;
    const double num = std::sqrt(r11 * r11 + 2.0 * r12 * r12 + r22 * r22);
    const double den = 2.0 * std::sqrt(at11 * at11 + at12 * at12 + at21 * at21 + at22 * at22) +
                       (v1 * v1 + v2 * v2) * ir + q_norm;
    const double rn = den > 0.0 ? num / den : num;
    if (!(rn < out.residual)) break;
    out.p11 = x11;
    out.p12 = x12;
    out.p22 = x22;
    out.residual = rn;
    out.k = Gain2{v1 * ir, v2 * ir};
    if (out.residual <= refine_above) {
      ++out.steps;
      break;
    }
  }
  return out;
}

}  // namespace

namespace {

// The body of ClearOfAxis2x1, inlined into the lean solve (which has the closed loop's numbers
// at hand: its abscissa is computed once) as well as behind the exported name.
[[gnu::always_inline]] inline bool ClearOfAxis2x1Inline(double trace, double det, double norm_h2, double factor) {
  if (!(factor > 0.0)) return true;
  // Derivation (the general test: ClearOfAxisByBound in src/linalg/axis_check.cpp). F = A - bK is
  // 2 x 2 with eigenvalues lambda = tau +- sqrt(Delta), tau = tr F / 2, Delta = tau^2 - det F;
  // the Hamiltonian's four are mu = {lambda_1, lambda_2, -conj lambda_1, -conj lambda_2}. With
  // F Hurwitz (tau < 0, det F > 0) and alpha = max Re lambda (the abscissa):
  //   Delta >= 0: lambda = tau +- sqrt(Delta) real, alpha = tau + sqrt(Delta), |alpha| <= |tau|;
  //     the six distances |mu_i - mu_j| are 2 sqrt(Delta) (twice), 2 |lambda_1| = 2 |alpha|,
  //     2 |lambda_2| and 2 |tau| (twice), so the smallest squared is 4 min(Delta, alpha^2);
  //     sum |mu|^2 = 2 (lambda_1^2 + lambda_2^2) = 4 (tau^2 + Delta).
  //   Delta < 0: lambda = tau +- i omega, omega^2 = -Delta, alpha = tau; the distances are
  //     2 omega (twice), 2 |tau| (twice) and 2 sqrt(tau^2 + omega^2) (twice): smallest squared
  //     4 min(-Delta, alpha^2); sum |mu|^2 = 4 (tau^2 + omega^2) = 4 (tau^2 - Delta).
  // So in both cases min |Re mu| = |alpha|, delta^2 = 4 min(|Delta|, alpha^2) and
  // sum |mu|^2 = 4 (tau^2 + |Delta|). Smith's bound for N = 4 (k = N - 1 = 3) is
  // kappa <= t^(3/2), t = 1 + dep^2 / (3 delta^2), with dep^2 = max(0, ||H||_F^2 - sum |mu|^2)
  // padded by 1e-8 ||H||_F^2 for the rounding of the computed eigenvalues, and the test
  // |alpha| > factor eps ||H||_F kappa becomes, squared,
  //   alpha^2 > (factor eps)^2 ||H||_F^2 t^3,   t = 1 + dep^2 / (12 min(|Delta|, alpha^2)).
  // It implies |alpha| > factor eps ||H||_F (t >= 1). delta = 0 (a double eigenvalue: t = inf)
  // and a non-finite norm fail it, as they fail the general test; every comparison fails on NaN.
  const double disc = 0.25 * trace * trace - det;
  const double alpha = disc >= 0.0 ? 0.5 * trace + std::sqrt(disc) : 0.5 * trace;
  const double alpha2 = alpha * alpha, abs_disc = std::abs(disc);
  const double sum2 = 4.0 * (0.25 * trace * trace + abs_disc);
  const double dep2 = std::max(0.0, norm_h2 - sum2) + 1e-8 * norm_h2;
  const double t = 1.0 + dep2 / (12.0 * std::min(abs_disc, alpha2));
  const double floor2 = factor * factor * kEps * kEps * norm_h2;
  return std::isfinite(norm_h2) && alpha2 > floor2 * (t * t * t);
}

// A sufficient form of ClearOfAxis2x1Inline with no square root and no division: the lean solve's
// time is set by its square roots and divisions (they share one unit), so the certificate uses
// none. alpha^2 is replaced by a lower bound and the inequality multiplied out; true implies
// ClearOfAxis2x1Inline's true, false leaves the decision to it.
//   Every squared quantity is scaled by s, the power of two with N = ||H||_F^2 s in [1, 2) (from
//   the exponent's bits: exact, no division). With T = tau^2 s, Dl = |Delta| s, Pd = det F s and
//   dep = dep^2 s = max(0, N - 4 (T + Dl)) + 1e-8 N: a complex pair has alpha^2 s = T; a real pair
//   has |alpha| = det F / (|tau| + sqrt(Delta)) >= det F / (2 |tau|), so alpha^2 s >= Pd^2 / (4 T).
//   Writing the bound as An / E ((T, 1) or (Pd^2, 4 T)) and m E = min(Dl E, An), the test
//   alpha^2 s > (factor eps)^2 N t^3, t = 1 + dep / (12 m), times E^4 m^3 becomes
//     An (12 m E)^3 > (factor eps)^2 N E (12 m E + dep E)^3,
//   with the right side raised by 1e-12 for the rounding of the bound. By Schur's inequality
//   4 (T + Dl) <= N < 2, so nothing overflows; an underflow or a NaN makes the test false.
[[gnu::always_inline]] inline bool ClearOfAxis2x1QuickInline(double trace, double det, double norm_h2, double factor) {
  const auto biased = static_cast<int>((std::bit_cast<std::uint64_t>(norm_h2) >> 52) & 0x7ff);
  if (biased < 1 || biased > 2045) return false;  // zero, subnormal, huge, infinite or NaN (or negative)
  const double s = std::bit_cast<double>(static_cast<std::uint64_t>(2046 - biased) << 52);
  const double N = norm_h2 * s;
  const double tau = 0.5 * trace;
  const double disc = tau * tau - det;
  const double T = tau * tau * s, Dl = std::abs(disc) * s, Pd = det * s;
  const double dep = std::max(0.0, N - 4.0 * (T + Dl)) + 1e-8 * N;
  const bool real = disc >= 0.0;
  const double An = real ? Pd * Pd : T, E = real ? 4.0 * T : 1.0;
  const double mE12 = 12.0 * std::min(Dl * E, An);
  const double sum = mE12 + dep * E;
  const double floor2 = (factor * kEps) * (factor * kEps) * (1.0 + 1e-12) * N;
  return An * (mE12 * mE12 * mE12) > floor2 * E * (sum * sum * sum);
}

}  // namespace

bool ClearOfAxis2x1(double trace, double det, double norm_h2, double factor) {
  return ClearOfAxis2x1Inline(trace, det, norm_h2, factor);
}

bool ClearOfAxis2x1Quick(double trace, double det, double norm_h2, double factor) {
  return ClearOfAxis2x1QuickInline(trace, det, norm_h2, factor);
}

Lean2x1Weights MakeLean2x1Weights(const M2& Q, double r) {
  Lean2x1Weights w;
  w.q11 = Q(0, 0);
  w.q12 = 0.5 * (Q(0, 1) + Q(1, 0));
  w.q22 = Q(1, 1);
  w.r = r;
  w.ir = 1.0 / r;
  w.q_norm = std::sqrt(w.q11 * w.q11 + 2.0 * w.q12 * w.q12 + w.q22 * w.q22);
  return w;
}

bool SolveCare2x1Lean(const M2& A, const Eigen::Vector2d& b, const M2& Q, double r, const CareOptions& options,
                      Lean2x1& out) {
  return SolveCare2x1Lean(A, b, MakeLean2x1Weights(Q, r), options, out);
}

bool SolveCare2x1Lean(const M2& A, const Eigen::Vector2d& b, const Lean2x1Weights& w, const CareOptions& options,
                      Lean2x1& out) {
  if (!(w.r > 0.0)) return false;
  const Scalars2x1 s{A(0, 0), A(0, 1), A(1, 0), A(1, 1), b(0), b(1), w.q11, w.q12, w.q22, w.r, w.ir};
  const std::optional<Gain2> k0 = OptimalPolynomialGain(s);
  if (!k0) return false;
  const double q_norm = w.q_norm;
  const Kleinman2 kl = KleinmanSteps(s, *k0, q_norm, options.refine_above);
  // The lean path must reach the refinement target itself: a problem where it cannot (close to the
  // imaginary axis, CAREX 2.5) is left to the subspace closed form and its refinement.
  const double res = kl.residual, k1 = kl.k.k1, k2 = kl.k.k2;
  if (!(res <= options.refine_above) || !(res <= options.fast_path_residual)) return false;
  const double l11 = s.a11 - s.b1 * k1, l12 = s.a12 - s.b1 * k2, l21 = s.a21 - s.b2 * k1, l22 = s.a22 - s.b2 * k2;
  const double tr = l11 + l22, det = l11 * l22 - l12 * l21;
  if (!(tr < 0.0 && det > 0.0) || !std::isfinite(kl.p11 + kl.p12 + kl.p22 + k1 + k2)) return false;
  const double disc = 0.25 * tr * tr - det;
  const double abscissa = disc >= 0.0 ? 0.5 * tr + std::sqrt(disc) : 0.5 * tr;  // < 0 here
  const double norm2 = l11 * l11 + l12 * l12 + l21 * l21 + l22 * l22;
  if (!(abscissa * abscissa > options.stability_margin * options.stability_margin * norm2)) return false;
  out.P << kl.p11, kl.p12, kl.p12, kl.p22;
  out.K << k1, k2;
  out.residual = res;
  out.abscissa = abscissa;
  out.closed_loop_norm2 = norm2;
  out.steps = kl.steps;
  // The certificate of CareOptions::axis_rounding_factor in closed form (ClearOfAxis2x1), its
  // division-free sufficient form first.
  const double a_norm2 = s.a11 * s.a11 + s.a12 * s.a12 + s.a21 * s.a21 + s.a22 * s.a22;
  const double g_norm = (s.b1 * s.b1 + s.b2 * s.b2) * s.ir;
  const double norm_h2 = HamiltonianNorm2x1Squared(a_norm2, q_norm, g_norm);
  const double factor = options.axis_rounding_factor;
  out.clear_of_axis = (factor > 0.0 && ClearOfAxis2x1QuickInline(tr, det, norm_h2, factor)) ||
                      ClearOfAxis2x1Inline(tr, det, norm_h2, factor);
  return true;
}

std::optional<CareResult> SolveCare2x1(const Eigen::MatrixXd& Ad, const Eigen::MatrixXd& Bd,
                                       const Eigen::MatrixXd& Qd, double r, const CareOptions& options) {
  const M2 A = Ad;
  const Eigen::Vector2d b = Bd.col(0);
  const M2 Q = Qd;
  const M2 G = b * b.transpose() / r;
  M4 H;
  H << A, -G, -Q, -A.transpose();
  // Even characteristic polynomial s^4 + a s^2 + c of a Hamiltonian: a = -tr(H^2) / 2, c = det H.
  const double pa = -((A * A).trace() + (G * Q).trace());
  const double pc = H.determinant();
  const double h_norm = H.cwiseAbs().colwise().sum().maxCoeff();
  // pc > 0 and 2 sqrt(pc) - pa > 0 hold when no eigenvalue is on the imaginary axis; margins keep
  // the square roots away from cancellation.
  const double h2 = std::max(h_norm, 1e-300) * std::max(h_norm, 1e-300);
  if (!(pc > 1e-12 * h2 * h2)) return std::nullopt;
  const double c0 = std::sqrt(pc);
  const double c1sq = 2.0 * c0 - pa;
  if (!(c1sq > 0.0)) return std::nullopt;
  const double c1 = std::sqrt(c1sq);
  const M4 Mst = H * H - c1 * H + c0 * M4::Identity();
  // Orthonormal basis of the (rank-2) range of Mst: the largest column, then the largest
  // remainder of the others after projecting it out.
  Eigen::Index i1;
  Mst.colwise().squaredNorm().maxCoeff(&i1);
  V4 u1 = Mst.col(i1);
  const double n1 = u1.norm();
  if (!(n1 > 0.0)) return std::nullopt;
  u1 /= n1;
  M4 Rem = Mst - u1 * (u1.transpose() * Mst);
  Eigen::Index i2;
  Rem.colwise().squaredNorm().maxCoeff(&i2);
  V4 u2 = Rem.col(i2);
  const double n2 = u2.norm();
  if (!(n2 > 1e-8 * n1)) return std::nullopt;
  u2 /= n2;
  M2 U1, U2;
  U1 << u1.head<2>(), u2.head<2>();
  U2 << u1.tail<2>(), u2.tail<2>();
  const double det_u1 = U1.determinant();
  const double rcond = std::abs(det_u1) / std::max(U1.squaredNorm(), 1e-300);
  if (!(rcond > options.min_rcond)) return std::nullopt;
  M2 P = U2 * U1.inverse();
  P = 0.5 * (P + P.transpose()).eval();

  double res = Residual2(A, G, Q, P);
  int steps = 0;
  for (; steps < 3 && res > options.refine_above; ++steps) {
    const M2 Ac = A - G * P;
    const M2 AtP = A.transpose() * P;
    const M2 R2 = AtP + AtP.transpose() - P * G * P + Q;
    M2 D;
    if (!Lyapunov2(Ac, R2, D)) break;
    const M2 Pn = P + D;
    const double rn = Residual2(A, G, Q, Pn);
    if (!(rn < res)) break;
    P = Pn;
    res = rn;
  }
  const M2 Acl = A - G * P;
  if (!(res <= options.fast_path_residual) || !Hurwitz2(Acl) || !P.allFinite()) return std::nullopt;
  const double abscissa = Abscissa2(Acl);  // < 0 here
  if (!(abscissa * abscissa > options.stability_margin * options.stability_margin * Acl.squaredNorm()))
    return std::nullopt;
  CareResult out;
  out.status = CareStatus::kSolved;
  out.P = P;
  out.K = (b.transpose() * P / r).eval();
  out.residual = res;
  out.closed_loop_abscissa = abscissa;
  out.rcond = rcond;
  out.refinement_steps = steps;
  out.method = CareMethod::kClosedForm;
  return out;
}

std::optional<CareResult> NewtonKleinman(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                         const Eigen::MatrixXd& Q, const Eigen::MatrixXd& G,
                                         const Eigen::LLT<Eigen::MatrixXd>& r_chol,
                                         const Eigen::MatrixXd& P0, const CareOptions& options) {
  Eigen::MatrixXd P = 0.5 * (P0 + P0.transpose());
  const Eigen::MatrixXd Ac0 = A - G * P;
  if (!(Eigen::EigenSolver<Eigen::MatrixXd>(Ac0, false).eigenvalues().real().maxCoeff() < 0.0))
    return std::nullopt;
  double res = RelativeResidual(A, G, Q, P);
  int it = 0;
  for (; it < options.max_newton_iterations && res > options.fast_path_residual; ++it) {
    // Kleinman: (A - G P)' P+ + P+ (A - G P) + Q + P G P = 0.
    const Eigen::MatrixXd Ac = A - G * P;
    Eigen::MatrixXd Pn = SolveLyapunov(Ac, Q + P * G * P);
    if (!Pn.allFinite()) return std::nullopt;
    Pn = 0.5 * (Pn + Pn.transpose()).eval();
    P = Pn;
    res = RelativeResidual(A, G, Q, P);
  }
  if (!(res <= options.fast_path_residual)) return std::nullopt;
  const Eigen::MatrixXd Acl = A - G * P;
  const double abscissa = Eigen::EigenSolver<Eigen::MatrixXd>(Acl, false).eigenvalues().real().maxCoeff();
  if (!(abscissa < -options.stability_margin * Acl.norm())) return std::nullopt;
  CareResult out;
  out.status = CareStatus::kSolved;
  out.P = P;
  out.K = r_chol.solve(B.transpose() * P);
  out.residual = res;
  out.closed_loop_abscissa = abscissa;
  out.rcond = 1.0;
  out.refinement_steps = it;
  out.method = CareMethod::kNewton;
  return out;
}

}  // namespace sdre::detail
