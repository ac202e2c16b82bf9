#include <sdre/control/spec_options.hpp>

#include <sdre/control/controller_option_keys.hpp>
#include <sdre/linalg/care_option_keys.hpp>

#include <algorithm>
#include <initializer_list>
#include <type_traits>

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

// A table's value as a spec option (the integer types are the report's).
SpecOptionValue Value(const OptionValue& v) {
  return std::visit(
      [](const auto& x) -> SpecOptionValue {
        using X = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<X, long long>) return static_cast<std::int64_t>(x);
        else if constexpr (std::is_same_v<X, std::vector<std::pair<std::string, double>>>) return std::string();
        else return x;
      },
      v);
}

// Every key of a table at its report path, but those in `own` (the spec shows them its own way).
template <typename S>
void AddKeys(std::vector<SpecOption>& out, const std::vector<OptionKey<S>>& keys, const S& s,
             std::initializer_list<std::string_view> own = {}) {
  for (const OptionKey<S>& k : keys)
    if (!k.report_path.empty() && std::find(own.begin(), own.end(), k.report_path) == own.end())
      out.push_back({std::string(k.report_path), Value(k.get(s))});
}

}  // namespace

std::vector<SpecOption> SpecOptions(const SdreSpec& s) {
  std::vector<SpecOption> out;
  AddKeys(out, CareOptionKeys(), s.care);
  out.push_back({"warm_start", Spelling(s.warm_start)});
  return out;
}

// The scenario table's keys (irl.* for the paper learner, rt.* for the real-time ones, whichever
// learner the spec has), then the members no key sets.
std::vector<SpecOption> SpecOptions(const IrlSdreSpec& s) {
  std::vector<SpecOption> out;
  AddKeys(out, IrlSdreSpecKeys(), s, {"initial_gain", "seed"});
  out.push_back({"irl.quadrature", Spelling(s.irl.quadrature)});
  out.push_back({"irl.rank_tolerance", s.irl.rank_tolerance});
  out.push_back({"rt.frequencies", Int(s.rt.frequencies)});
  out.push_back({"rt.max_frequency", s.rt.max_frequency});
  out.push_back({"source", Spelling(s.source)});
  out.push_back({"initial_gain", Rows(s.initial_gain)});
  out.push_back({"seed", static_cast<std::uint64_t>(s.seed)});
  return out;
}

std::vector<SpecOption> SpecOptions(const UncontrolledSpec&) { return {}; }

std::vector<SpecOption> SpecOptions(const ControllerSpec& spec) {
  return std::visit([](const auto& s) { return SpecOptions(s); }, spec);
}

}  // namespace sdre
