#include "numerics/worker_pool.hpp"

#include <exception>

namespace soilpen::detail {

namespace {
// Set while a thread runs a pool's job: a nested run() then stays on that thread (waiting
// for the pool from inside its own job would never end).
thread_local bool inside_job = false;

// Runs job with inside_job set; returns what it threw, if anything.
std::exception_ptr run_marked(const std::function<void()>& job) {
  inside_job = true;
  std::exception_ptr error;
  try {
    job();
  } catch (...) {
    error = std::current_exception();
  }
  inside_job = false;
  return error;
}
}  // namespace

WorkerPool::WorkerPool(int threads) {
  for (int i = 1; i < threads; ++i) workers_.emplace_back([this] { work_loop(); });
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : workers_) t.join();
}

void WorkerPool::work_loop() {
  std::uint64_t seen = 0;
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
    if (stop_) return;
    seen = generation_;
    const std::function<void()>* job = job_;
    lock.unlock();
    std::exception_ptr error = run_marked(*job);
    lock.lock();
    if (error && !error_) error_ = error;
    if (--busy_ == 0) finished_.notify_one();
  }
}

void WorkerPool::run(const std::function<void()>& job) {
  if (inside_job || workers_.empty()) {
    job();
    return;
  }
  std::lock_guard<std::mutex> turn(run_mutex_);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    job_ = &job;
    error_ = nullptr;
    busy_ = static_cast<int>(workers_.size());
    ++generation_;
  }
  wake_.notify_all();
  // The workers hold `job`: wait for them before anything leaves this function.
  std::exception_ptr error = run_marked(job);
  std::unique_lock<std::mutex> lock(mutex_);
  finished_.wait(lock, [&] { return busy_ == 0; });
  job_ = nullptr;
  if (!error) error = error_;
  lock.unlock();
  if (error) std::rethrow_exception(error);
}

}  // namespace soilpen::detail
