#include <sdre/control/controller.hpp>

namespace sdre {

GainOutput MakeGainOutput(int m, int n) {
  GainOutput out;
  out.K = Eigen::MatrixXd::Zero(m, n);
  // P is sized by the controllers that fill it (has_P), on their first fill.
  return out;
}

}  // namespace sdre
