#pragma once
/// @file
/// Models written as text: matrix entries that are numbers or expressions in the state names,
/// named constants, named sub-expressions and (where allowed) the time t, evaluated by muParser:
/// + - * / ^, comparisons and `c ? a : b`, sin cos tan asin acos atan atan2 sinh cosh tanh asinh
/// acosh atanh exp log (natural) ln log2 log10 sqrt abs sign rint min max sum avg, and added here
/// sinc(x) = sin(x)/x (sinc(0) = 1), hypot(a, b), sec, csc, cot, clamp(x, lo, hi); constant pi.

#include <sdre/model/model.hpp>

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace sdre {

/// A matrix of expressions, row-major: rows[i][j] is the text of entry (i, j).
using ExpressionMatrix = std::vector<std::vector<std::string>>;

/// A named expression: `name = "text"`.
struct NamedExpression {
  std::string name;
  std::string text;
};

/// Where the time t may appear in a model's expressions.
enum class TimeUse {
  kPlant,       ///< in f, g and the sub-expressions they use (the SDC model A, B, Q, R is time-free)
  kEverywhere,  ///< also in A, B, Q, R (a time-varying SDC model)
  kNowhere,     ///< nowhere (the model is declared time-free)
};

/// Everything needed to build a Model from text.
struct ExpressionModelSpec {
  std::string name;
  std::vector<std::string> states;          ///< n state names (valid identifiers)
  std::vector<std::string> inputs;          ///< m input names
  std::map<std::string, double> constants;  ///< usable in every expression
  ExpressionMatrix A, B, Q, R;              ///< n x n, n x m, n x n, m x m
  std::vector<std::string> f;               ///< optional plant drift (n entries); empty: A(x) x
  ExpressionMatrix g;                       ///< optional plant input matrix (n x m); empty: B(x)
  /// Named sub-expressions, in order: each may use the states, the constants, t (as `time`
  /// allows) and the expressions before it, and every matrix may use any of them. At each state
  /// an expression is evaluated once for each matrix that needs it (one that uses neither a
  /// state nor t is a constant, evaluated once here).
  std::vector<NamedExpression> expressions;
  TimeUse time = TimeUse::kPlant;
};

/// The values of constants given as expressions, in order: each may use pi, the functions and
/// the constants before it. A name in `overrides` takes that value instead of its expression
/// (a sweep over a constant), and the constants after it see the new value.
/// @throws ExpressionError ("constants.NAME") for a bad expression, a name used twice, a
/// reference to itself or to a later constant, or a value that is not finite.
std::map<std::string, double> EvaluateConstants(const std::vector<NamedExpression>& constants,
                                                const std::map<std::string, double>& overrides = {});

/// The names of the functions an expression may call (muParser's built-ins and the added ones).
std::vector<std::string> ExpressionFunctionNames();

/// Error in an expression model spec: which entry ("A[1][0]", "f[1]", "constants.k") and why.
class ExpressionError : public std::invalid_argument {
 public:
  ExpressionError(std::string entry, const std::string& what)
      : std::invalid_argument(entry + ": " + what), entry_(std::move(entry)) {}
  const std::string& entry() const { return entry_; }

 private:
  std::string entry_;
};

/// Compiles the spec into a Model whose functions evaluate the expressions. Every expression is
/// parsed and checked up front (syntax, unknown variables, sizes), so a Model that is returned
/// evaluates without errors. A matrix whose entries are all constant is a constant function
/// (evaluated once per evaluator). The returned Model is a value like any other: copies may be
/// used from several threads at once, because every ModelEvaluator (one per simulation, so per
/// thread) evaluates through muParser objects of its own. Those are parsed once and then reused:
/// an evaluator that ends hands its parsers to a pool shared by the model's copies (behind a
/// mutex, the only mutable state they share), and the next evaluator takes them instead of
/// parsing again. A reused parser gives the same bits as a fresh one.
/// @throws ExpressionError (a std::invalid_argument) naming the entry and the problem.
Model MakeExpressionModel(const ExpressionModelSpec& spec);

}  // namespace sdre
