// The policy-iteration core (policy_iteration.hpp) and its explicit instantiations: every fixed
// size the library's fast path uses is instantiated here, once, and nowhere else.
#include <sdre/control/policy_iteration.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

namespace sdre::detail {

// The sizes: the general (dynamic) learners, and the fast path's N1 x N1 systems of
// (n, m) = (2, 1), (3, 1), (4, 1), (4, 2) with N1 = n(n+1)/2 = 3, 6, 10, 10.
template class LeastSquares<Eigen::Dynamic, Eigen::Dynamic>;
template class LeastSquares<3, 3>;
template class LeastSquares<6, 6>;
template class LeastSquares<10, 10>;
template bool PositiveDefinite<Eigen::Dynamic>(const Eigen::MatrixXd&);
template bool PositiveDefinite<2>(const Eigen::Matrix<double, 2, 2>&);
template bool PositiveDefinite<3>(const Eigen::Matrix<double, 3, 3>&);
template bool PositiveDefinite<4>(const Eigen::Matrix<double, 4, 4>&);

}  // namespace sdre::detail
