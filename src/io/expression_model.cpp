#include <sdre/io/expression_model.hpp>
#include <sdre/util/did_you_mean.hpp>

#include <muParser.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <utility>

namespace sdre {
namespace {

// muParser's built-in functions are the ones the header promises (+ a few more: asinh acosh
// atanh log2 log10 ln sign rint sum avg min max); its `log` is the natural logarithm, as in C and
// MATLAB (checked in expression_model_test.cpp). `pi` is added as a constant beside muParser's
// own `_pi` and `_e`.
constexpr double kPi = 3.14159265358979323846;

// The functions added to muParser's: what SDC factorizations and mechanical models need.
// sinc makes sin(q) = sinc(q) q exact at q = 0 (the usual SDC factorization of a pendulum).
double Sinc(double x) { return x == 0.0 ? 1.0 : std::sin(x) / x; }
double Hypot(double a, double b) { return std::hypot(a, b); }
double Sec(double x) { return 1.0 / std::cos(x); }
double Csc(double x) { return 1.0 / std::sin(x); }
double Cot(double x) { return std::cos(x) / std::sin(x); }
double Clamp(double x, double lo, double hi) { return x < lo ? lo : (x > hi ? hi : x); }

void DefineFunctions(mu::Parser& p) {
  p.DefineFun("sinc", Sinc);
  p.DefineFun("hypot", Hypot);
  p.DefineFun("sec", Sec);
  p.DefineFun("csc", Csc);
  p.DefineFun("cot", Cot);
  p.DefineFun("clamp", Clamp);
}

// The name of the time in expressions.
const std::string kTime = "t";

// muParser refuses longer names (ParserBase MaxLenIdentifier, muParserDef.h: 100); a name is
// checked against it when the model is read, so the parser is never given one.
constexpr std::size_t kMaxNameLength = 100;

bool IsIdentifier(const std::string& s) {
  if (s.empty() || s.size() > kMaxNameLength) return false;
  const auto alpha = [](char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; };
  if (!alpha(s[0])) return false;
  for (char c : s)
    if (!alpha(c) && !(c >= '0' && c <= '9')) return false;
  return true;
}

std::string Trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::string JoinNames(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) out += (i ? ", " : "") + names[i];
  return out;
}

std::string Show(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

// A plain number ("1", "-0.5", "2e-3") read exactly, without a parser: most entries of B, Q and
// R are numbers, and a constant entry costs nothing at evaluation time.
bool ParseNumber(const std::string& text, double* value) {
  const std::string t = Trim(text);
  if (t.empty()) return false;
  const char* end = t.data() + t.size();
  const auto [ptr, ec] = std::from_chars(t.data(), end, *value);
  return ec == std::errc() && ptr == end && std::isfinite(*value);
}

// muParser treats `x1 = 2` as an assignment to the state variable, which would change the state
// seen by the entries evaluated after it: refuse any '=' that is not part of == <= >= !=.
bool HasAssignment(const std::string& e) {
  for (std::size_t i = 0; i < e.size(); ++i) {
    if (e[i] != '=') continue;
    const char prev = i > 0 ? e[i - 1] : ' ';
    const char next = i + 1 < e.size() ? e[i + 1] : ' ';
    if (next == '=') {
      ++i;
      continue;
    }
    if (prev != '<' && prev != '>' && prev != '!' && prev != '=') return true;
  }
  return false;
}

// The immutable description every parser of a model is built from. Every parser sees the
// constants (and the sub-expressions folded to constants) as constants, and the states, the time
// and the state-dependent sub-expressions as variables at the addresses its binding gives.
struct Context {
  std::map<std::string, double> constants;
  std::vector<std::string> state_names;
  std::vector<std::string> expression_names;  // the state- or time-dependent sub-expressions, in order
  std::vector<std::string> expression_texts;
  std::vector<std::vector<int>> expression_deps;  // the earlier ones each one uses (indices)
  std::vector<bool> expression_time;              // whether each depends on t (itself or through deps)
  std::map<std::string, double> folded;           // sub-expressions without state or time: constants

  // `expressions`: how many of the expression variables to define (the first k), and where
  // their values are; time: where t is (null: t is not defined).
  std::unique_ptr<mu::Parser> NewParser(std::vector<double>* state, double* time = nullptr,
                                        std::vector<double>* expressions = nullptr, std::size_t k = 0) const {
    auto p = std::make_unique<mu::Parser>();
    DefineFunctions(*p);
    p->DefineConst("pi", kPi);
    for (const auto& [name, value] : constants) p->DefineConst(name, value);
    for (const auto& [name, value] : folded) p->DefineConst(name, value);
    if (state != nullptr)
      for (std::size_t i = 0; i < state_names.size(); ++i) p->DefineVar(state_names[i], &(*state)[i]);
    if (time != nullptr) p->DefineVar(kTime, time);
    if (expressions != nullptr)
      for (std::size_t i = 0; i < k; ++i) p->DefineVar(expression_names[i], &(*expressions)[i]);
    return p;
  }
};

// muParser refuses an expression of MaxLenExpression = 20000 characters or more (muParserDef.h);
// a matrix's entries are joined into pieces below it.
constexpr std::size_t kMaxJoinedLength = 19999;

// One matrix (or vector) of the model, compiled: the constant entries in `base`, the others as
// comma-separated muParser expressions (each under muParser's length limit) whose results go to
// `slots` (column-major indices).
struct Program {
  struct Piece {
    std::string joined;
    std::vector<Eigen::Index> slots;
  };
  Eigen::MatrixXd base;
  std::vector<Piece> pieces;  // empty when every entry is constant
  std::vector<int> needed;    // the sub-expressions to evaluate first, in order
  bool Constant() const { return pieces.empty(); }
};

// One binding's compiled matrix: its muParser objects and the buffers their variables point to.
// A muParser object is not reentrant (it evaluates on an internal stack and reads the state from
// the addresses given to DefineVar), so a set of parsers serves one evaluator (one thread) at a
// time. Every evaluation writes the state and the time and evaluates every sub-expression it reads
// before reading it, so a set that evaluated elsewhere before gives the same bits as a fresh one.
class Parsers {
 public:
  Parsers(const Context& context, const Program& program)
      : state_(context.state_names.size(), 0.0), expressions_(context.expression_names.size(), 0.0),
        base_(program.base) {
    const std::size_t all = expressions_.size();
    for (const int e : program.needed) {
      auto parser = context.NewParser(&state_, &time_, &expressions_, static_cast<std::size_t>(e));
      parser->SetExpr(context.expression_texts[static_cast<std::size_t>(e)]);
      parser->Eval();
      needed_.push_back({std::move(parser), e});
    }
    for (const Program::Piece& piece : program.pieces) {
      Part part{context.NewParser(&state_, &time_, &expressions_, all), piece.slots};
      part.parser->SetExpr(piece.joined);
      int count = 0;
      part.parser->Eval(count);  // compiles to bytecode now, not at the first evaluation
      if (count != static_cast<int>(part.slots.size()))
        throw std::logic_error("expression model: " + std::to_string(part.slots.size()) + " expressions gave " +
                               std::to_string(count) + " results");
      parts_.push_back(std::move(part));
    }
  }

  void Evaluate(double t, const Eigen::Ref<const Eigen::VectorXd>& x, double* out) {
    for (std::size_t i = 0; i < state_.size(); ++i) state_[i] = x(static_cast<Eigen::Index>(i));
    time_ = t;
    for (Needed& e : needed_) expressions_[static_cast<std::size_t>(e.index)] = e.parser->Eval();
    for (Eigen::Index k = 0; k < base_.size(); ++k) out[k] = base_.data()[k];
    for (Part& part : parts_) {
      int count = 0;
      const double* r = part.parser->Eval(count);
      for (std::size_t k = 0; k < part.slots.size(); ++k) out[part.slots[k]] = r[k];
    }
  }

 private:
  struct Part {
    std::unique_ptr<mu::Parser> parser;
    std::vector<Eigen::Index> slots;
  };
  struct Needed {
    std::unique_ptr<mu::Parser> parser;
    int index;
  };
  std::vector<double> state_;        // the parsers' variables point here: never resized
  double time_ = 0.0;
  std::vector<double> expressions_;  // the sub-expressions' values at the current point
  Eigen::MatrixXd base_;
  std::vector<Needed> needed_;
  std::vector<Part> parts_;
};

// The idle parser sets of one matrix, shared by its source and by every binding it gave out (a
// binding may outlive the model). Parsing costs far more than evaluating: making the paper
// model's A anew was a third of a whole simulation of the paper's row (model_benchmark), and
// every simulation makes an evaluator. So a binding takes an idle set when there is one and hands
// it back when it ends; the pool holds at most as many sets as bindings were ever alive at once
// (one per thread of a sweep). The mutex is the only shared mutable state of a model.
class ParserPool {
 public:
  std::unique_ptr<Parsers> Take() {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (idle_.empty()) return nullptr;
    std::unique_ptr<Parsers> p = std::move(idle_.back());
    idle_.pop_back();
    return p;
  }
  void Give(std::unique_ptr<Parsers> p) noexcept {
    try {
      const std::lock_guard<std::mutex> lock(mutex_);
      idle_.push_back(std::move(p));
    } catch (...) {  // no memory (or no lock) to keep it: it is simply freed
    }
  }

 private:
  std::mutex mutex_;
  std::vector<std::unique_ptr<Parsers>> idle_;
};

// The Program itself is shared and never changes; each binding evaluates it through parsers of its
// own (fresh, or idle ones from the pool).
template <typename Value>
class ProgramSource final : public detail::FunctionSource<Value> {
 public:
  ProgramSource(std::shared_ptr<const Context> context, Program program)
      : context_(std::move(context)), program_(std::move(program)), pool_(std::make_shared<ParserPool>()) {}

  std::unique_ptr<detail::BoundFunction<Value>> Bind(const std::string&, Eigen::Index, Eigen::Index) const override {
    std::unique_ptr<Parsers> parsers = pool_->Take();
    if (!parsers) parsers = std::make_unique<Parsers>(*context_, program_);
    return std::make_unique<Bound>(std::move(parsers), pool_);
  }

 private:
  class Bound final : public detail::BoundFunction<Value> {
   public:
    Bound(std::unique_ptr<Parsers> parsers, std::shared_ptr<ParserPool> pool)
        : parsers_(std::move(parsers)), pool_(std::move(pool)) {}
    Bound(const Bound&) = delete;
    Bound& operator=(const Bound&) = delete;
    ~Bound() override { pool_->Give(std::move(parsers_)); }
    void Evaluate(double t, const Eigen::Ref<const Eigen::VectorXd>& x, double* out) override {
      parsers_->Evaluate(t, x, out);
    }

   private:
    std::unique_ptr<Parsers> parsers_;
    std::shared_ptr<ParserPool> pool_;
  };

  std::shared_ptr<const Context> context_;
  Program program_;
  std::shared_ptr<ParserPool> pool_;
};

template <typename Value>
ModelFunction<Value> MakeFunction(const std::shared_ptr<const Context>& context, Program program) {
  if (program.Constant()) {
    Value value = program.base;
    return ModelFunction<Value>::Constant(std::move(value));
  }
  return ModelFunction<Value>::FromSource(std::make_shared<ProgramSource<Value>>(context, std::move(program)));
}

class Compiler {
 public:
  Compiler(Context& context, TimeUse time, std::size_t expressions)
      : context_(context), time_use_(time), state_(context.state_names.size(), 0.0), expressions_(expressions, 0.0) {
    const auto probe = context.NewParser(nullptr);
    for (const auto& [name, cb] : probe->GetFunDef()) functions_.insert(name);
  }

  const std::set<std::string>& functions() const { return functions_; }

  // The sub-expressions, in order: each checked like an entry, against the states, the constants,
  // t and the expressions before it. One with neither state nor time in it is folded to a constant.
  void CompileExpressions(const std::vector<NamedExpression>& all) {
    all_ = &all;
    for (std::size_t k = 0; k < all.size(); ++k) {
      const std::string entry = "expressions." + all[k].name;
      const std::string& text = all[k].text;
      CheckText(entry, text);
      auto checker = context_.NewParser(&state_, time_use_ == TimeUse::kNowhere ? nullptr : &time_, &expressions_,
                                        context_.expression_names.size());
      double value = 0.0;
      const std::set<std::string> used = Parse(*checker, entry, text, &value, time_use_ != TimeUse::kNowhere, k);
      if (used.empty()) {  // a constant
        if (!std::isfinite(value)) throw ExpressionError(entry, "'" + text + "' evaluates to " + Show(value));
        context_.folded[all[k].name] = value;
        continue;
      }
      std::vector<int> deps;
      bool time = false;
      for (const std::string& v : used) {
        if (v == kTime) time = true;
        const int e = ExpressionIndex(v);
        if (e >= 0) {
          deps.push_back(e);
          if (context_.expression_time[static_cast<std::size_t>(e)]) time = true;
        }
      }
      context_.expression_names.push_back(all[k].name);
      context_.expression_texts.push_back(text);
      context_.expression_deps.push_back(deps);
      context_.expression_time.push_back(time);
    }
  }

  // Compiles a rows x cols matrix named `name` (entries "name[i][j]"); `time`: whether t may appear.
  Program Compile(const std::string& name, const ExpressionMatrix& M, std::size_t rows, std::size_t cols, bool time) {
    if (M.size() != rows)
      throw ExpressionError(name, "must be " + std::to_string(rows) + " x " + std::to_string(cols) + ", got " +
                                      std::to_string(M.size()) + (M.size() == 1 ? " row" : " rows"));
    for (std::size_t i = 0; i < rows; ++i)
      if (M[i].size() != cols)
        throw ExpressionError(name + "[" + std::to_string(i) + "]",
                              "row " + std::to_string(i) + " of " + name + " must have " + std::to_string(cols) +
                                  " entries (" + name + " is " + std::to_string(rows) + " x " + std::to_string(cols) +
                                  "), got " + std::to_string(M[i].size()));
    std::vector<std::pair<std::string, std::string>> entries;  // (name, text), column-major
    for (std::size_t j = 0; j < cols; ++j)
      for (std::size_t i = 0; i < rows; ++i)
        entries.emplace_back(name + "[" + std::to_string(i) + "][" + std::to_string(j) + "]", M[i][j]);
    return Build(name, entries, static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols), time);
  }

  Program CompileVector(const std::string& name, const std::vector<std::string>& v, std::size_t rows, bool time) {
    if (v.size() != rows)
      throw ExpressionError(name, "must have " + std::to_string(rows) + " entries, got " + std::to_string(v.size()));
    std::vector<std::pair<std::string, std::string>> entries;
    for (std::size_t i = 0; i < rows; ++i) entries.emplace_back(name + "[" + std::to_string(i) + "]", v[i]);
    return Build(name, entries, static_cast<Eigen::Index>(rows), 1, time);
  }

 private:
  int ExpressionIndex(const std::string& name) const {
    const auto& names = context_.expression_names;
    const auto it = std::find(names.begin(), names.end(), name);
    return it == names.end() ? -1 : static_cast<int>(it - names.begin());
  }

  Program Build(const std::string& matrix, const std::vector<std::pair<std::string, std::string>>& entries,
                Eigen::Index rows, Eigen::Index cols, bool time) {
    Program p;
    p.base = Eigen::MatrixXd::Zero(rows, cols);
    std::set<int> needed;
    mu::Parser& checker = Checker(time);
    for (std::size_t k = 0; k < entries.size(); ++k) {
      const auto& [entry, text] = entries[k];
      double value = 0.0;
      if (ParseNumber(text, &value)) {
        p.base.data()[k] = value;
        continue;
      }
      CheckText(entry, text);
      const std::set<std::string> used = Parse(checker, entry, text, &value, time, std::string::npos);
      if (used.empty()) {  // no state, time or sub-expression in it: evaluated once, here
        if (!std::isfinite(value)) throw ExpressionError(entry, "'" + text + "' evaluates to " + Show(value));
        p.base.data()[k] = value;
        continue;
      }
      for (const std::string& v : used) {
        const int e = ExpressionIndex(v);
        if (e < 0) continue;
        if (!time && context_.expression_time[static_cast<std::size_t>(e)])
          throw ExpressionError(entry, "'" + text + "' uses the sub-expression '" + v + "', which depends on the time t, but " +
                                           TimeRule(matrix));
        Close(e, needed);
      }
      // (Parse has parsed the entry alone, so it is under the limit by itself.)
      if (p.pieces.empty() || p.pieces.back().joined.size() + text.size() + 4 > kMaxJoinedLength)
        p.pieces.emplace_back();
      Program::Piece& piece = p.pieces.back();
      // (alone in its piece an entry needs no parentheses: Parse found one expression in it)
      piece.joined += piece.joined.empty() ? text : ", (" + text + ")";
      piece.slots.push_back(static_cast<Eigen::Index>(k));
    }
    p.needed.assign(needed.begin(), needed.end());  // ascending: the order written
    return p;
  }

  // e and every sub-expression it needs, into `needed`.
  void Close(int e, std::set<int>& needed) const {
    if (!needed.insert(e).second) return;
    for (const int d : context_.expression_deps[static_cast<std::size_t>(e)]) Close(d, needed);
  }

  mu::Parser& Checker(bool time) {
    std::unique_ptr<mu::Parser>& c = time ? with_time_ : without_time_;
    if (!c) c = context_.NewParser(&state_, time ? &time_ : nullptr, &expressions_, context_.expression_names.size());
    return *c;
  }

  std::string TimeRule(const std::string& matrix) const {
    if (time_use_ == TimeUse::kNowhere) return "the model is declared time-free ([model] time_varying = false)";
    return matrix + " is part of the SDC model, which is time-free unless [model] time_varying = true (t may appear "
                    "in f and g)";
  }

  static void CheckText(const std::string& entry, const std::string& text) {
    if (Trim(text).empty()) throw ExpressionError(entry, "empty expression");
    if (HasAssignment(text))
      throw ExpressionError(entry, "assignment '=' is not allowed in '" + text + "' (compare with ==)");
  }

  // Parses one entry or sub-expression (index `self` among all of them, or npos) and returns the
  // variables it uses; *value is its value when it uses none.
  std::set<std::string> Parse(mu::Parser& parser, const std::string& entry, const std::string& text, double* value,
                              bool time, std::size_t self) {
    int count = 0;
    const double* r = nullptr;
    try {
      parser.SetExpr(text);
      r = parser.Eval(count);
    } catch (const mu::Parser::exception_type& e) {
      throw ExpressionError(entry, Explain(e, text, time, entry, self));
    }
    if (count != 1)
      throw ExpressionError(entry, "'" + text + "' has " + std::to_string(count) +
                                       " comma-separated expressions; an entry is one expression");
    std::set<std::string> used;
    for (const auto& [name, address] : parser.GetUsedVar()) used.insert(name);
    if (used.empty()) *value = r[0];
    return used;
  }

  std::string Explain(const mu::Parser::exception_type& e, const std::string& text, bool time, const std::string& entry,
                      std::size_t self) const {
    const std::string& token = e.GetToken();
    if (e.GetCode() == mu::ecUNASSIGNABLE_TOKEN && IsIdentifier(token)) {
      if (functions_.count(token) != 0)
        return "function '" + token + "' must be followed by '(' in '" + text + "'";
      const auto pos = static_cast<std::size_t>(e.GetPos());
      const auto after = pos + token.size() <= text.size() ? text.find_first_not_of(" \t", pos + token.size())
                                                           : std::string::npos;
      if (after != std::string::npos && text[after] == '(') {
        const std::vector<std::string> names(functions_.begin(), functions_.end());
        return "unknown function '" + token + "' in '" + text + "'; " + DidYouMean(token, names) + "the functions are " +
               JoinNames(names);
      }
      if (token == kTime && !time) {
        const std::string matrix = entry.substr(0, entry.find('['));
        return "the time 't' in '" + text + "': " + TimeRule(entry.compare(0, 12, "expressions.") == 0 ? "the model" : matrix);
      }
      if (all_ != nullptr)
        for (std::size_t k = 0; k < all_->size(); ++k)
          if ((*all_)[k].name == token && (self == std::string::npos || k >= self))
            return k == self ? "'" + text + "' refers to itself ('" + token + "')"
                             : "'" + text + "' refers to '" + token +
                                   "', which is defined after it (sub-expressions are evaluated in the order written)";
      std::vector<std::string> constants = {"pi"};
      for (const auto& [name, v] : context_.constants) constants.push_back(name);
      std::vector<std::string> known = context_.state_names;
      known.insert(known.end(), constants.begin(), constants.end());
      std::string expressions;
      if (all_ != nullptr)
        for (std::size_t k = 0; k < all_->size() && k < self; ++k) {
          known.push_back((*all_)[k].name);
          expressions += (expressions.empty() ? "" : ", ") + (*all_)[k].name;
        }
      if (time) known.push_back(kTime);
      return "unknown variable '" + token + "' in '" + text + "'; " + DidYouMean(token, known) + "the states are " +
             JoinNames(context_.state_names) + "; the constants are " + JoinNames(constants) +
             (expressions.empty() ? "" : "; the sub-expressions are " + expressions) + (time ? "; the time is t" : "");
    }
    // muParser's messages mostly say where ("... found at position 4"); add it when one does not.
    const bool add_position = e.GetPos() >= 0 && static_cast<std::size_t>(e.GetPos()) < text.size() &&
                              e.GetMsg().find("position") == std::string::npos;
    return "syntax error in '" + text + "': " + e.GetMsg() +
           (add_position ? " (at position " + std::to_string(e.GetPos()) + ")" : "");
  }

  Context& context_;
  TimeUse time_use_;
  const std::vector<NamedExpression>* all_ = nullptr;
  std::vector<double> state_;        // what the checkers' variables point to
  double time_ = 0.0;
  std::vector<double> expressions_;  // sized for all sub-expressions up front: never resized
  std::unique_ptr<mu::Parser> with_time_, without_time_;
  std::set<std::string> functions_;
};

std::set<std::string> ReservedNames() {
  std::set<std::string> reserved = {"pi", "_pi", "_e", kTime};
  mu::Parser probe;
  DefineFunctions(probe);
  for (const auto& [name, cb] : probe.GetFunDef()) reserved.insert(name);
  return reserved;
}

std::string ReservedWhy(const std::string& name) {
  return name == kTime ? "'t' is the time" : "'" + name + "' is the name of a built-in function or constant";
}

std::string NameProblem(const std::string& name) {
  if (name.size() > kMaxNameLength)
    return "a name of " + std::to_string(name.size()) + " characters is too long (at most " +
           std::to_string(kMaxNameLength) + ")";
  return "'" + name + "' is not a valid name (a letter or _, then letters, digits or _)";
}

void CheckNames(const std::string& what, const std::vector<std::string>& names, std::set<std::string>& taken,
                const std::set<std::string>& reserved) {
  for (std::size_t i = 0; i < names.size(); ++i) {
    const std::string entry = what + "[" + std::to_string(i) + "]";
    const std::string& name = names[i];
    if (!IsIdentifier(name))
      throw ExpressionError(entry, NameProblem(name));
    if (reserved.count(name) != 0) throw ExpressionError(entry, ReservedWhy(name));
    if (!taken.insert(name).second) throw ExpressionError(entry, "the name '" + name + "' is used twice");
  }
}

}  // namespace

std::vector<std::string> ExpressionFunctionNames() {
  mu::Parser probe;
  DefineFunctions(probe);
  std::vector<std::string> out;
  for (const auto& [name, cb] : probe.GetFunDef()) out.push_back(name);
  return out;
}

std::map<std::string, double> EvaluateConstants(const std::vector<NamedExpression>& constants,
                                                const std::map<std::string, double>& overrides) {
  const std::set<std::string> reserved = ReservedNames();
  std::map<std::string, double> values;
  for (std::size_t k = 0; k < constants.size(); ++k) {
    const auto& [name, text] = constants[k];
    const std::string entry = "constants." + name;
    if (!IsIdentifier(name)) throw ExpressionError(entry, NameProblem(name));
    if (reserved.count(name) != 0) throw ExpressionError(entry, ReservedWhy(name));
    if (values.count(name) != 0) throw ExpressionError(entry, "the name '" + name + "' is used twice");
    double value = 0.0;
    if (const auto it = overrides.find(name); it != overrides.end()) {
      value = it->second;
    } else if (!ParseNumber(text, &value)) {
      if (Trim(text).empty()) throw ExpressionError(entry, "empty expression");
      if (HasAssignment(text)) throw ExpressionError(entry, "assignment '=' is not allowed in '" + text + "'");
      Context c;
      c.constants = values;
      const auto parser = c.NewParser(nullptr);
      int count = 0;
      try {
        parser->SetExpr(text);
        const double* r = parser->Eval(count);
        if (count == 1) value = r[0];
      } catch (const mu::Parser::exception_type& e) {
        const std::string& token = e.GetToken();
        if (e.GetCode() == mu::ecUNASSIGNABLE_TOKEN && IsIdentifier(token)) {
          for (std::size_t j = k; j < constants.size(); ++j)
            if (constants[j].name == token)
              throw ExpressionError(entry, j == k ? "'" + text + "' refers to itself"
                                                  : "'" + text + "' refers to '" + token +
                                                        "', which is defined after it (a constant may use the "
                                                        "constants before it)");
          std::vector<std::string> known = {"pi"};
          for (const auto& [n, v] : values) known.push_back(n);
          throw ExpressionError(entry, "unknown name '" + token + "' in '" + text + "'; " + DidYouMean(token, known) +
                                           "a constant may use pi, the functions and the constants before it (" +
                                           JoinNames(known) + ")");
        }
        throw ExpressionError(entry, "syntax error in '" + text + "': " + e.GetMsg());
      }
      if (count != 1) throw ExpressionError(entry, "'" + text + "' is not one expression");
    }
    if (!std::isfinite(value)) throw ExpressionError(entry, "must be finite, got " + Show(value));
    values[name] = value;
  }
  return values;
}

Model MakeExpressionModel(const ExpressionModelSpec& spec) {
  const std::size_t n = spec.states.size();
  const std::size_t m = spec.inputs.size();
  if (n == 0) throw ExpressionError("states", "at least one state is required");
  if (m == 0) throw ExpressionError("inputs", "at least one input is required");

  const std::set<std::string> reserved = ReservedNames();
  std::set<std::string> taken;
  CheckNames("states", spec.states, taken, reserved);
  CheckNames("inputs", spec.inputs, taken, reserved);
  for (const auto& [name, value] : spec.constants) {
    const std::string entry = "constants." + name;
    if (!IsIdentifier(name)) throw ExpressionError(entry, NameProblem(name));
    if (reserved.count(name) != 0) throw ExpressionError(entry, ReservedWhy(name));
    if (!taken.insert(name).second)
      throw ExpressionError(entry, "the name '" + name + "' is also a state or input name");
    if (!std::isfinite(value)) throw ExpressionError(entry, "must be finite, got " + Show(value));
  }
  for (const NamedExpression& e : spec.expressions) {
    const std::string entry = "expressions." + e.name;
    if (!IsIdentifier(e.name)) throw ExpressionError(entry, NameProblem(e.name));
    if (reserved.count(e.name) != 0) throw ExpressionError(entry, ReservedWhy(e.name));
    if (!taken.insert(e.name).second)
      throw ExpressionError(entry, "the name '" + e.name + "' is also a state, input, constant or earlier sub-expression");
  }

  auto context = std::make_shared<Context>();
  context->constants = spec.constants;
  context->state_names = spec.states;
  Compiler c(*context, spec.time, spec.expressions.size());
  c.CompileExpressions(spec.expressions);
  const bool sdc_time = spec.time == TimeUse::kEverywhere;
  const bool plant_time = spec.time != TimeUse::kNowhere;
  Model model;
  model.name = spec.name;
  model.num_states = static_cast<int>(n);
  model.num_inputs = static_cast<int>(m);
  model.state_names = spec.states;
  model.input_names = spec.inputs;
  model.A = MakeFunction<Eigen::MatrixXd>(context, c.Compile("A", spec.A, n, n, sdc_time));
  model.B = MakeFunction<Eigen::MatrixXd>(context, c.Compile("B", spec.B, n, m, sdc_time));
  model.Q = MakeFunction<Eigen::MatrixXd>(context, c.Compile("Q", spec.Q, n, n, sdc_time));
  model.R = MakeFunction<Eigen::MatrixXd>(context, c.Compile("R", spec.R, m, m, sdc_time));
  if (!spec.f.empty()) model.f = MakeFunction<Eigen::VectorXd>(context, c.CompileVector("f", spec.f, n, plant_time));
  if (!spec.g.empty()) model.g = MakeFunction<Eigen::MatrixXd>(context, c.Compile("g", spec.g, n, m, plant_time));
  return model;
}

}  // namespace sdre
