// No heap allocation after set-up in the paper rows that promise it (docs/architecture.md, "The
// hot path"): SDRE, uncontrolled and IRL-SDRE with the known_b learner, on the paper scenario as
// benchmarks/paper_benchmark.cpp times them (tolerance check off: it re-runs the loop, set-up
// included, at tighter tolerances).
//
// Its own executable: it replaces the global operator new / delete and the malloc family (Eigen
// allocates with malloc) by counting versions, which must not be linked into the other tests,
// and it is not built under the sanitizers, whose runtimes own those entry points.
//
// "After set-up", precisely: the model's A(x) is wrapped so that every evaluation through the
// closed loop's own binding (the first one a run makes; bindings made later, for rollouts or a
// data source, count as inside the loop) records the allocation counter. Set-up is everything
// before the loop's kSetUpEvaluations-th evaluation of A (construction of the evaluator, the
// controller and the loop, the initial gain, the first accepted steps); the window ends at the
// loop's last evaluation of A, so the result's assembly after the integration is not counted.
// The row is run once before the measured run, so that first-use initialisations (locale, static
// tables) are not counted either. The property: zero allocations in the window of the second run.
#include <gtest/gtest.h>

#include <sdre/control/irl_sdre.hpp>
#include <sdre/io/scenario.hpp>
#include <sdre/sim/simulate.hpp>

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <memory>
#include <new>
#include <string>
#include <vector>

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

// glibc's own entry points, under the names it exports for interposers.
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
void __libc_free(void* p);

void* malloc(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(count, size);
}
void* realloc(void* p, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(alignment, size);
}
void* memalign(std::size_t alignment, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  *out = __libc_memalign(alignment, size);
  return *out != nullptr || size == 0 ? 0 : ENOMEM;
}
}

namespace {
void* CountedNew(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = __libc_malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* CountedNewAligned(std::size_t size, std::align_val_t alignment) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = __libc_memalign(static_cast<std::size_t>(alignment), size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t size) { return CountedNew(size); }
void* operator new[](std::size_t size) { return CountedNew(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size == 0 ? 1 : size);
}
void* operator new(std::size_t size, std::align_val_t a) { return CountedNewAligned(size, a); }
void* operator new[](std::size_t size, std::align_val_t a) { return CountedNewAligned(size, a); }
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }

namespace sdre {
namespace {

constexpr int kSetUpEvaluations = 20;

// The allocation counter at each evaluation of A through the loop's binding (storage reserved
// before the run, so recording allocates nothing).
struct Probe {
  std::vector<long> at_evaluation;
  std::vector<double> t;
  int bindings = 0;
  void Reset() {
    at_evaluation.clear();
    t.clear();
    at_evaluation.reserve(1 << 20);
    t.reserve(1 << 20);
    bindings = 0;
  }
};

class ProbedSource final : public detail::FunctionSource<Eigen::MatrixXd> {
 public:
  ProbedSource(MatrixFunction inner, Probe* probe) : inner_(std::move(inner)), probe_(probe) {}
  std::unique_ptr<detail::BoundFunction<Eigen::MatrixXd>> Bind(const std::string& name, Eigen::Index rows,
                                                                Eigen::Index cols) const override {
    const bool loop = probe_->bindings++ == 0;
    return std::make_unique<Bound>(inner_.Bind(name, rows, cols), loop ? probe_ : nullptr);
  }

 private:
  struct Bound final : detail::BoundFunction<Eigen::MatrixXd> {
    Bound(std::unique_ptr<detail::BoundFunction<Eigen::MatrixXd>> inner, Probe* probe)
        : inner(std::move(inner)), probe(probe) {}
    void Evaluate(double t, const Eigen::Ref<const Eigen::VectorXd>& x, double* out) override {
      if (probe != nullptr && probe->at_evaluation.size() < probe->at_evaluation.capacity()) {
        probe->at_evaluation.push_back(g_allocations.load(std::memory_order_relaxed));
        probe->t.push_back(t);
      }
      inner->Evaluate(t, x, out);
    }
    std::unique_ptr<detail::BoundFunction<Eigen::MatrixXd>> inner;
    Probe* probe;
  };
  MatrixFunction inner_;
  Probe* probe_;
};

struct Window {
  long allocations = 0;       // in the window
  std::size_t evaluations = 0;  // of A through the loop's binding, in all
  double first_t = 0.0;       // t of the first evaluation after which the counter moved (if any)
  int accepted_steps = 0;
};

Window MeasureRow(const ControllerSpec& spec) {
  Scenario sc = PaperScenario(1);
  sc.sim.tolerance_check = false;
  Probe probe;
  Model model = sc.model;
  model.A = MatrixFunction::FromSource(std::make_shared<ProbedSource>(sc.model.A, &probe));
  Window w;
  for (int pass = 0; pass < 2; ++pass) {  // the first run warms up what is initialised on first use
    probe.Reset();
    const sdre::Run run = Simulate(model, spec, sc.sim);
    w.accepted_steps = static_cast<int>(run.stats.accepted_steps);
  }
  const std::vector<long>& c = probe.at_evaluation;
  w.evaluations = c.size();
  if (c.size() <= static_cast<std::size_t>(kSetUpEvaluations)) return w;
  w.allocations = c.back() - c[kSetUpEvaluations];
  for (std::size_t i = kSetUpEvaluations + 1; i < c.size(); ++i)
    if (c[i] != c[i - 1]) {
      w.first_t = probe.t[i - 1];
      break;
    }
  return w;
}

void ExpectNoAllocationInTheLoop(const std::string& row, const ControllerSpec& spec) {
  const Window w = MeasureRow(spec);
  // The window must be the integration: far more evaluations than the set-up takes.
  ASSERT_GT(w.evaluations, static_cast<std::size_t>(10 * kSetUpEvaluations)) << row;
  ASSERT_GT(w.accepted_steps, 20) << row;
  EXPECT_EQ(w.allocations, 0) << row << ": " << w.allocations << " heap allocations inside the integration ("
                              << w.evaluations << " evaluations of A(x), " << w.accepted_steps
                              << " accepted steps); the first after the evaluation at t = " << w.first_t;
}

TEST(PaperRowAllocations, SdreAllocatesNothingAfterSetUp) { ExpectNoAllocationInTheLoop("sdre", SdreSpec{}); }

TEST(PaperRowAllocations, UncontrolledAllocatesNothingAfterSetUp) {
  ExpectNoAllocationInTheLoop("uncontrolled", UncontrolledSpec{});
}

TEST(PaperRowAllocations, KnownBAllocatesNothingAfterSetUp) {
  IrlSdreSpec spec;
  spec.learner = IrlLearner::kKnownB;
  ExpectNoAllocationInTheLoop("irl_sdre known_b", spec);
}

// The window sees allocations where a row makes them: the paper's own IRL learner (pole placement
// and fresh rollouts at every request) allocates inside the loop, so the same measurement fails
// there.
TEST(PaperRowAllocations, TheWindowSeesTheAllocationsOfARowThatMakesThem) {
  IrlSdreSpec spec;
  spec.learner = IrlLearner::kPaper;
  const Window w = MeasureRow(spec);
  EXPECT_GT(w.evaluations, static_cast<std::size_t>(10 * kSetUpEvaluations));
  EXPECT_GT(w.allocations, 100);
}

// The counters count: a run's set-up allocates (the evaluator, the controller, the output
// storage), so a probe that saw nothing would be a probe that does not work.
TEST(PaperRowAllocations, TheCounterSeesTheSetUp) {
  const long before = g_allocations.load();
  Scenario sc = PaperScenario(1);
  sc.sim.tolerance_check = false;
  const sdre::Run run = Simulate(sc.model, SdreSpec{}, sc.sim);
  EXPECT_GT(run.stats.accepted_steps, 0);
  EXPECT_GT(g_allocations.load() - before, 0);
  const long mid = g_allocations.load();
  auto* p = new std::vector<double>(100);
  EXPECT_EQ(g_allocations.load() - mid, 2);  // the vector and its storage
  delete p;
}

}  // namespace
}  // namespace sdre
