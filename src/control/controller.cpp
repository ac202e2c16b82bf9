#include <sdre/control/controller.hpp>

namespace sdre {

GainOutput MakeGainOutput(int m, int n) {
  GainOutput out;
  out.K = Eigen::MatrixXd::Zero(m, n);
  out.P = Eigen::MatrixXd::Zero(n, n);
  return out;
}

}  // namespace sdre
