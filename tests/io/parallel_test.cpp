// The one thread pool of io (src/io/parallel.hpp): every index once, on several threads; after a
// failure nothing more is started and the lowest failing index's exception comes out.
#include "io/parallel.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace {

using sdre::detail::ParallelFor;
using sdre::detail::WorkerCount;

TEST(ParallelFor, RunsEveryIndexOnceOnSeveralThreads) {
  constexpr std::size_t kCount = 2000;
  std::vector<std::atomic<int>> runs(kCount);
  std::mutex mutex;
  std::set<std::thread::id> threads;
  // Whether the caller takes tasks must not depend on the scheduler: the other workers wait (at
  // most 10 s in all) until the caller has run one, so a pool whose caller only waited would fail
  // here after the timeout instead of passing by chance (on a loaded machine the other threads
  // may otherwise take all 2000 before the caller takes one).
  const std::thread::id caller = std::this_thread::get_id();
  std::atomic<bool> caller_ran{false}, gave_up{false};
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  ParallelFor(kCount, 4, [&](std::size_t k) {
    if (std::this_thread::get_id() == caller) caller_ran = true;
    while (!caller_ran && !gave_up) {
      if (std::chrono::steady_clock::now() > deadline) gave_up = true;
      std::this_thread::yield();
    }
    runs[k].fetch_add(1);
    const std::lock_guard<std::mutex> lock(mutex);
    threads.insert(std::this_thread::get_id());
  });
  for (std::size_t k = 0; k < kCount; ++k) ASSERT_EQ(runs[k].load(), 1) << k;
  EXPECT_GE(threads.size(), 1u);
  EXPECT_LE(threads.size(), 4u);
  EXPECT_EQ(threads.count(std::this_thread::get_id()), 1u) << "the caller is one of the workers";
}

TEST(ParallelFor, OneThreadRunsInOrderOnTheCaller) {
  std::vector<std::size_t> order;
  const std::thread::id caller = std::this_thread::get_id();
  ParallelFor(5, 1, [&](std::size_t k) {
    EXPECT_EQ(std::this_thread::get_id(), caller);
    order.push_back(k);
  });
  EXPECT_EQ(order, (std::vector<std::size_t>{0, 1, 2, 3, 4}));
  ParallelFor(0, 4, [](std::size_t) { ADD_FAILURE() << "no index for no tasks"; });
}

TEST(ParallelFor, AFailureStopsTheHandingOutAndItsExceptionComesOut) {
  std::vector<std::size_t> ran;
  try {
    ParallelFor(10, 1, [&](std::size_t k) {
      ran.push_back(k);
      if (k == 3) throw std::runtime_error("task 3");
    });
    ADD_FAILURE() << "expected the task's exception";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "task 3");
  }
  EXPECT_EQ(ran, (std::vector<std::size_t>{0, 1, 2, 3}));
}

TEST(ParallelFor, TheLowestFailingIndexWins) {
  // Index 5 fails at once, index 1 only after 5 has: both are running when they fail.
  std::atomic<bool> five_failed{false};
  try {
    ParallelFor(6, 6, [&](std::size_t k) {
      if (k == 5) {
        five_failed = true;
        throw std::runtime_error("task 5");
      }
      if (k == 1) {
        while (!five_failed) std::this_thread::yield();
        throw std::runtime_error("task 1");
      }
    });
    ADD_FAILURE() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "task 1");
  }
}

TEST(WorkerCount, IsBetweenOneAndTheTasks) {
  EXPECT_EQ(WorkerCount(3, 10), 3);
  EXPECT_EQ(WorkerCount(8, 2), 2);
  EXPECT_EQ(WorkerCount(8, 0), 1);
  EXPECT_GE(WorkerCount(0, 1000), 1);
  EXPECT_EQ(WorkerCount(0, 1), 1);
}

}  // namespace
