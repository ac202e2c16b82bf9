#include <sdre/control/spec_options.hpp>

namespace sdre {
namespace {

// Enums of the specs without an EnumNames table, spelled as their members are named.
std::string Spelling(CareWarmStart w) { return w == CareWarmStart::kPreviousSolution ? "previous_solution" : "none"; }

std::string Spelling(IrlDataSourceKind s) {
  return s == IrlDataSourceKind::kRk4LocalModel ? "rk4_local_model" : "euler_local_model";
}

std::string Spelling(IrlQuadrature q) {
  switch (q) {
    case IrlQuadrature::kPaperTrapz: return "paper_trapz";
    case IrlQuadrature::kTrapz: return "trapz";
    case IrlQuadrature::kSource: return "source";
  }
  return "unknown";
}

std::int64_t Int(long long v) { return static_cast<std::int64_t>(v); }

std::vector<std::vector<double>> Rows(const Eigen::MatrixXd& m) {
  std::vector<std::vector<double>> rows(static_cast<std::size_t>(m.rows()));
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) rows[static_cast<std::size_t>(i)].push_back(m(i, j));
  return rows;
}

void AddCare(std::vector<SpecOption>& out, const CareOptions& c) {
  out.push_back({"care.method", std::string(NameOf(c.method))});
  out.push_back({"care.imaginary_axis_tolerance", c.imaginary_axis_tolerance});
  out.push_back({"care.min_rcond", c.min_rcond});
  out.push_back({"care.stability_margin", c.stability_margin});
  out.push_back({"care.axis_rounding_factor", c.axis_rounding_factor});
  out.push_back({"care.warn_margin", c.warn_margin});
  out.push_back({"care.residual_tolerance", c.residual_tolerance});
  out.push_back({"care.scale", c.scale});
  out.push_back({"care.balance", c.balance});
  out.push_back({"care.max_refinement_steps", Int(c.max_refinement_steps)});
  out.push_back({"care.refine_above", c.refine_above});
  out.push_back({"care.fast_path_residual", c.fast_path_residual});
  out.push_back({"care.pencil_below_rcond", c.pencil_below_rcond});
  out.push_back({"care.max_newton_iterations", Int(c.max_newton_iterations)});
}

}  // namespace

std::vector<SpecOption> SpecOptions(const SdreSpec& s) {
  std::vector<SpecOption> out;
  AddCare(out, s.care);
  out.push_back({"warm_start", Spelling(s.warm_start)});
  return out;
}

std::vector<SpecOption> SpecOptions(const IrlSdreSpec& s) {
  std::vector<SpecOption> out;
  out.push_back({"learner", std::string(NameOf(s.learner))});
  out.push_back({"irl.max_iterations", Int(s.irl.max_iterations)});
  out.push_back({"irl.rollouts", Int(s.irl.rollouts)});  // 0: automatic, max(15, n(n+1))
  out.push_back({"irl.sample_time", s.irl.sample_time});
  out.push_back({"irl.window", s.irl.window});
  out.push_back({"irl.noise", s.irl.noise});
  out.push_back({"irl.tolerance", s.irl.tolerance});
  out.push_back({"irl.quadrature", Spelling(s.irl.quadrature)});
  out.push_back({"irl.rank_tolerance", s.irl.rank_tolerance});
  out.push_back({"rt.iterations", Int(s.rt.iterations)});
  out.push_back({"rt.tolerance", s.rt.tolerance});
  out.push_back({"rt.max_iterations", Int(s.rt.max_iterations)});
  out.push_back({"rt.window", s.rt.window});
  out.push_back({"rt.steps", Int(s.rt.steps)});
  out.push_back({"rt.rollouts", Int(s.rt.rollouts)});
  out.push_back({"rt.exploration", s.rt.exploration});
  out.push_back({"rt.frequencies", Int(s.rt.frequencies)});
  out.push_back({"rt.max_frequency", s.rt.max_frequency});
  out.push_back({"source", Spelling(s.source)});
  out.push_back({"initial_poles", s.initial_poles});
  out.push_back({"initial_gain", Rows(s.initial_gain)});
  out.push_back({"seed", static_cast<std::uint64_t>(s.seed)});
  out.push_back({"max_rollout_samples", s.max_rollout_samples});
  return out;
}

std::vector<SpecOption> SpecOptions(const UncontrolledSpec&) { return {}; }

std::vector<SpecOption> SpecOptions(const ControllerSpec& spec) {
  return std::visit([](const auto& s) { return SpecOptions(s); }, spec);
}

}  // namespace sdre
