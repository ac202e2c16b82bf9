#include <sdre/control/uncontrolled.hpp>

namespace sdre {
namespace {

class UncontrolledController final : public Controller {
 public:
  void Compute(double, const Eigen::Ref<const Eigen::VectorXd>&, const SdcMatrices&, GainOutput& out) override {
    out.K.setZero();
    out.status = GainStatus::kOk;
  }
  bool ConstantGain() const override { return true; }
};

}  // namespace

std::unique_ptr<Controller> MakeController(const UncontrolledSpec&, const Model& model) {
  model.Validate();
  return std::make_unique<UncontrolledController>();
}

}  // namespace sdre
