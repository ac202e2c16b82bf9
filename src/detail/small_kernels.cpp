#include "detail/small_kernels.hpp"

namespace sdre::detail {
namespace {

void LinearRhsAny(const double* A, const double* G, const double* x, const double* u, double* dx, long n, long m) {
  for (long i = 0; i < n; ++i) dx[i] = 0.0;
  for (long j = 0; j < n; ++j)
    for (long i = 0; i < n; ++i) dx[i] += A[i + j * n] * x[j];
  for (long j = 0; j < m; ++j)
    for (long i = 0; i < n; ++i) dx[i] += G[i + j * n] * u[j];
}

void AddInputAny(const double* G, const double* u, double* dx, long n, long m) {
  for (long j = 0; j < m; ++j)
    for (long i = 0; i < n; ++i) dx[i] += G[i + j * n] * u[j];
}

double RunningCostAny(const double* Q, const double* R, const double* x, const double* u, long n, long m) {
  double c = 0.0;
  for (long j = 0; j < n; ++j) {
    double col = 0.0;
    for (long i = 0; i < n; ++i) col += Q[i + j * n] * x[i];
    c += col * x[j];
  }
  for (long j = 0; j < m; ++j) {
    double col = 0.0;
    for (long i = 0; i < m; ++i) col += R[i + j * m] * u[i];
    c += col * u[j];
  }
  return c;
}

void FeedbackAny(const double* K, const double* x, double* u, long n, long m) {
  for (long i = 0; i < m; ++i) {
    double acc = 0.0;
    for (long j = 0; j < n; ++j) acc -= K[i + j * m] * x[j];
    u[i] = acc;
  }
}

template <int N, int M>
SmallKernels Fixed() {
  return {[](const double* A, const double* G, const double* x, const double* u, double* dx, long, long) {
            LinearRhsFixed<N, M>(A, G, x, u, dx);
          },
          [](const double* G, const double* u, double* dx, long, long) { AddInputFixed<N, M>(G, u, dx); },
          [](const double* Q, const double* R, const double* x, const double* u, long, long) {
            return RunningCostFixed<N, M>(Q, R, x, u);
          },
          [](const double* K, const double* x, double* u, long, long) { FeedbackFixed<N, M>(K, x, u); }};
}

template <int N>
SmallKernels FixedN(long m) {
  switch (m) {
    case 1: return Fixed<N, 1>();
    case 2: return Fixed<N, 2>();
    case 3: return Fixed<N, 3>();
    default: return {&LinearRhsAny, &AddInputAny, &RunningCostAny, &FeedbackAny};
  }
}

}  // namespace

SmallKernels KernelsFor(long n, long m) {
  switch (n) {
    case 1: return FixedN<1>(m);
    case 2: return FixedN<2>(m);
    case 3: return FixedN<3>(m);
    case 4: return FixedN<4>(m);
    default: return {&LinearRhsAny, &AddInputAny, &RunningCostAny, &FeedbackAny};
  }
}

}  // namespace sdre::detail
