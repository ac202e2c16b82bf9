#include <sdre/control/sdre.hpp>

#include <sdre/control/controller_option_keys.hpp>

#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

#include "detail/checks.hpp"

namespace sdre {

SdreSpec SdreSpec::Read(const SettingsTable& t, int n) {
  SdreSpec s;
  ReadOptionKeys(t, SdreSpecKeys(), s);
  if (const std::optional<OptionError> e = CheckSdreSpec(s, n)) t.FailOption(*e);
  return s;
}

std::vector<std::string> SdreSpec::Keys() { return OptionNames(SdreSpecKeys()); }

bool SdreSpec::IsValid(int n, std::string* why) const {
  const std::optional<OptionError> e = CheckSdreSpec(*this, n);
  if (e && why != nullptr) *why = e->Message();
  return !e;
}

namespace {

// The CARE names its data (A, B), (Q, A); here they are the SDC matrices at the state the
// message ends with: "care: (A(x), B(x)) is not stabilizable: ... at x = [...]".
std::string AtState(std::string message) {
  for (const auto& [plain, at_x] : {std::pair<std::string, std::string>{"(A, B)", "(A(x), B(x))"},
                                    std::pair<std::string, std::string>{"(Q, A)", "(Q(x), A(x))"}})
    if (const auto at = message.find(plain); at != std::string::npos) message.replace(at, plain.size(), at_x);
  return message;
}

class SdreController final : public Controller {
 public:
  SdreController(const Model& model, const SdreSpec& spec)
      : spec_(spec),
        solver_(model.num_states, model.num_inputs, spec.care),
        want_P_(spec.warm_start == CareWarmStart::kPreviousSolution) {}

  void Compute(double, const Eigen::Ref<const Eigen::VectorXd>& x, const SdcMatrices& s, GainOutput& out) override {
    ++requests_;
    out.has_P = false;
    const CareResult* solved = nullptr;
    try {
      solved = spec_.warm_start == CareWarmStart::kPreviousSolution && have_P_
                   ? &solver_.SolveFrom(s.A, s.B, s.Q, s.R, committed_P_)
                   : &solver_.Solve(s.A, s.B, s.Q, s.R);
    } catch (const std::invalid_argument& e) {  // Q(x) not symmetric, R(x) not positive definite, ...
      // The solvers refuse non-finite data with this exception (their argument checks), so the
      // finiteness test is made here, off the hot path, to name the model's fault.
      if (!s.AllFinite()) out.Fail(ModelFault::kNonFinite, "the SDC matrices are not finite", x);
      else out.Fail(ModelFault::kInvalid, e.what(), x);
      return;
    }
    const CareResult& care = *solved;
    ++solves_;
    if (!care.ok()) {
      out.Fail(care.status, AtState(care.message), x);
      return;
    }
    out.K = care.K;
    if (want_P_) {
      out.P = care.P;
      out.has_P = true;
    }
    out.status = GainStatus::kOk;
  }

  void Commit(const GainOutput& out) override {
    if (spec_.warm_start == CareWarmStart::kPreviousSolution && out.ok() && out.has_P) {
      committed_P_ = out.P;
      have_P_ = true;
    }
  }

  bool EnableP() override {
    want_P_ = true;
    return true;
  }

  ControllerReport Report() const override {
    ControllerReport r;
    r.values.push_back({"care_solves", static_cast<double>(solves_), true, true});
    return r;
  }

 private:
  SdreSpec spec_;
  CareSolver solver_;  // its storage is reused by every solve
  bool want_P_ = false;
  Eigen::MatrixXd committed_P_;  // the warm start: P at the last committed point
  bool have_P_ = false;
  long requests_ = 0, solves_ = 0;
};

}  // namespace

std::unique_ptr<Controller> MakeController(const SdreSpec& spec, const Model& model) {
  model.Validate();
  std::string why;
  if (!spec.IsValid(model.num_states, &why)) throw std::invalid_argument("sdre controller: " + why);
  return std::make_unique<SdreController>(model, spec);
}

}  // namespace sdre
