#include <sdre/control/controller.hpp>

#include "detail/checks.hpp"

namespace sdre {

GainOutput MakeGainOutput(int m, int n) {
  GainOutput out;
  out.K = Eigen::MatrixXd::Zero(m, n);
  // P is sized by the controllers that fill it (has_P), on their first fill.
  return out;
}

void GainOutput::Fail(Cause why_cause, const std::string& why, const Eigen::Ref<const Eigen::VectorXd>& x) {
  status = GainStatus::kFailed;
  cause = why_cause;
  message = why + " at x = " + detail::ShowVector(x);
}

}  // namespace sdre
