// The persistent worker pool behind ThreadEvaluator (src/numerics/worker_pool.hpp): every run()
// reaches every thread, the workers are the same threads from one run() to the next (so
// their thread_local solvers are kept), a nested run() stays on its thread instead of
// deadlocking, and an exception thrown in any thread reaches the caller after all returned.
#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "numerics/worker_pool.hpp"
#include "soilpen/reliability/reliability.hpp"

namespace {

using soilpen::detail::WorkerPool;

TEST(WorkerPool, EveryRunReachesTheSameThreadsAndAllWork) {
  WorkerPool pool(3);
  std::set<std::thread::id> first_ids;
  for (int run = 0; run < 200; ++run) {
    std::mutex mutex;
    std::set<std::thread::id> ids;
    std::atomic<int> next{0};
    std::vector<int> hits(1000, 0);
    pool.run([&] {
      {
        std::lock_guard<std::mutex> lock(mutex);
        ids.insert(std::this_thread::get_id());
      }
      for (int i = next++; i < 1000; i = next++) ++hits[i];
    });
    for (int h : hits) ASSERT_EQ(h, 1);
    ASSERT_EQ(ids.size(), 3u);  // two workers and the caller, every time
    if (run == 0) first_ids = ids;
    ASSERT_EQ(ids, first_ids);  // the same threads: no new thread per run
  }
}

TEST(WorkerPool, NestedRunStaysOnItsThread) {
  WorkerPool pool(2);
  std::atomic<int> inner_calls{0};
  pool.run([&] { pool.run([&] { ++inner_calls; }); });
  EXPECT_EQ(inner_calls, 2);  // once per thread of the outer run, each on its own thread
}

TEST(WorkerPool, AnExceptionReachesTheCallerAfterEveryThreadReturned) {
  WorkerPool pool(2);
  const std::thread::id caller = std::this_thread::get_id();
  std::atomic<int> returned{0};
  // Thrown on the worker only, then on the caller only.
  EXPECT_THROW(pool.run([&] {
    ++returned;
    if (std::this_thread::get_id() != caller) throw std::runtime_error("worker");
  }),
               std::runtime_error);
  EXPECT_EQ(returned, 2);
  EXPECT_THROW(pool.run([&] {
    if (std::this_thread::get_id() == caller) throw std::logic_error("caller");
  }),
               std::logic_error);
  // The pool still works afterwards.
  std::atomic<int> calls{0};
  pool.run([&] { ++calls; });
  EXPECT_EQ(calls, 2);
}

// The evaluator on the pool: results at their own index, the same for 1, 2 and 3 threads,
// batch after batch, down to batches smaller than the thread count.
TEST(WorkerPool, ThreadEvaluatorGivesEachPointItsOwnResult) {
  const soilpen::LimitStateFunction g = [](std::span<const double> u) { return u[0] * u[0] - 7; };
  const soilpen::PointFunction point = [](std::uint64_t i, std::span<double> u) {
    u[0] = static_cast<double>(i);
  };
  const soilpen::ThreadEvaluator one(1), two(2), three(3);
  for (std::uint64_t count : {1u, 2u, 5u, 63u, 2048u}) {
    const auto a = one.evaluate(count, 1, point, g);
    for (const soilpen::ThreadEvaluator* e : {&two, &three}) {
      const auto b = e->evaluate(count, 1, point, g);
      ASSERT_EQ(b.size(), count);
      for (std::uint64_t i = 0; i < count; ++i) {
        ASSERT_EQ(b[i].g, a[i].g);
        ASSERT_EQ(b[i].g, static_cast<double>(i * i) - 7);
      }
    }
  }
}

}  // namespace
