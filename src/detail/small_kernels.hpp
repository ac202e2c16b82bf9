#pragma once
// The closed loop's per-evaluation arithmetic on raw column-major storage: the plant's
// x' = A x + G u, the running cost x'Qx + u'Ru and the feedback u = -K x. For the sizes SDRE lives
// on, loops whose trip counts the compiler knows (instantiated for n <= 4, m <= 3) are several
// times cheaper than general loops over run-time sizes; other sizes take the general loops.

#include <cstddef>

namespace sdre::detail {

/// dx = A x + G u (A n x n, G n x m).
template <int N, int M>
inline void LinearRhsFixed(const double* A, const double* G, const double* x, const double* u, double* dx) {
  for (int i = 0; i < N; ++i) {
    double acc = 0.0;
    for (int j = 0; j < N; ++j) acc += A[i + j * N] * x[j];
    for (int j = 0; j < M; ++j) acc += G[i + j * N] * u[j];
    dx[i] = acc;
  }
}

/// dx += G u (G n x m).
template <int N, int M>
inline void AddInputFixed(const double* G, const double* u, double* dx) {
  for (int i = 0; i < N; ++i) {
    double acc = dx[i];
    for (int j = 0; j < M; ++j) acc += G[i + j * N] * u[j];
    dx[i] = acc;
  }
}

/// x'Qx + u'Ru.
template <int N, int M>
inline double RunningCostFixed(const double* Q, const double* R, const double* x, const double* u) {
  double c = 0.0;
  for (int j = 0; j < N; ++j) {
    double col = 0.0;
    for (int i = 0; i < N; ++i) col += Q[i + j * N] * x[i];
    c += col * x[j];
  }
  for (int j = 0; j < M; ++j) {
    double col = 0.0;
    for (int i = 0; i < M; ++i) col += R[i + j * M] * u[i];
    c += col * u[j];
  }
  return c;
}

/// u = -K x (K m x n).
template <int N, int M>
inline void FeedbackFixed(const double* K, const double* x, double* u) {
  for (int i = 0; i < M; ++i) {
    double acc = 0.0;
    for (int j = 0; j < N; ++j) acc -= K[i + j * M] * x[j];
    u[i] = acc;
  }
}

/// The kernels for one (n, m), chosen once per simulation.
struct SmallKernels {
  void (*linear_rhs)(const double* A, const double* G, const double* x, const double* u, double* dx, long n, long m);
  void (*add_input)(const double* G, const double* u, double* dx, long n, long m);
  double (*running_cost)(const double* Q, const double* R, const double* x, const double* u, long n, long m);
  void (*feedback)(const double* K, const double* x, double* u, long n, long m);
};

/// The kernels for n states and m inputs.
SmallKernels KernelsFor(long n, long m);

}  // namespace sdre::detail
