// Fuzz target "care_json": the input reader of `sdre care` (ReadCareProblem, apps/sdre/care.cpp),
// then, for a problem of at most 8 states and inputs (so that an execution stays fast), the
// solve of every --method the tool offers, as the tool makes it (newton from the Schur solution
// of the problem with Q doubled). A solve may refuse its input (std::invalid_argument: sizes,
// symmetry, R not positive definite); a result that says solved keeps the promises of
// CareStatus::kSolved.
#include <sdre/linalg/care.hpp>

#include <Eigen/Dense>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <new>
#include <sstream>
#include <stdexcept>
#include <string>

#include "care_input.hpp"
#include "fuzz_contract.hpp"

namespace {

constexpr Eigen::Index kMaxSize = 8;

bool Small(const Eigen::MatrixXd& M) { return M.rows() <= kMaxSize && M.cols() <= kMaxSize; }

void CheckSolved(const sdre::CareResult& r, const sdre::cli::CareProblem& p, const sdre::CareOptions& options) {
  using sdre::fuzz::FuzzCheck;
  if (!r.ok()) {
    FuzzCheck(!r.message.empty(), "a CARE that is not solved says why (CareResult::message)");
    return;
  }
  const Eigen::Index n = p.A.rows(), m = p.B.cols();
  FuzzCheck(r.P.rows() == n && r.P.cols() == n, "solved: P is n x n");
  FuzzCheck(r.K.rows() == m && r.K.cols() == n, "solved: K is m x n");
  FuzzCheck(r.P.allFinite() && r.K.allFinite(), "solved: P and K are finite");
  FuzzCheck(std::isfinite(r.residual) && r.residual <= options.residual_tolerance,
            "solved: the residual is below CareOptions::residual_tolerance");
  FuzzCheck(r.closed_loop_abscissa < 0.0, "solved: A - BK is Hurwitz (closed_loop_abscissa < 0)");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  sdre::cli::CareProblem p;
  try {
    p = sdre::cli::ReadCareProblem(in, "fuzz.json");
  } catch (const std::invalid_argument&) {  // the tool's exit 2, with a message
    return 0;
  } catch (const std::bad_alloc&) {
    return 0;
  }
  if (!Small(p.A) || !Small(p.B) || !Small(p.Q) || !Small(p.R)) return 0;
  for (const auto& [method, name] : sdre::EnumNames<sdre::CareMethod>::kNames) {
    (void)name;
    sdre::CareOptions options;
    options.method = method;
    try {
      if (method == sdre::CareMethod::kNewton) {
        sdre::CareOptions schur = options;
        schur.method = sdre::CareMethod::kSchur;
        const sdre::CareResult w = sdre::SolveCare(p.A, p.B, 2.0 * p.Q, p.R, schur);
        const Eigen::MatrixXd warm = w.ok() ? w.P : Eigen::MatrixXd::Zero(p.A.rows(), p.A.cols());
        CheckSolved(sdre::SolveCareNewton(p.A, p.B, p.Q, p.R, warm, options), p, options);
      } else {
        CheckSolved(sdre::SolveCare(p.A, p.B, p.Q, p.R, options), p, options);
      }
    } catch (const std::invalid_argument&) {  // refused: sizes, symmetry, R not positive definite
      return 0;
    }
  }
  return 0;
}
