// Internal: a fixed set of worker threads that live as long as the pool, so that a caller
// running many short parallel loops (the reliability methods evaluate batches of 256-2048
// points, subset simulation many more of its chains) pays neither thread start-up nor the
// workers' thread_local solver set-up (SUNContext, CVODE and ARKODE memory) again each time.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace soilpen::detail {

class WorkerPool {
 public:
  /// `threads` - 1 workers; the thread calling run() is the last one.
  explicit WorkerPool(int threads);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  /// Runs `job` once on every worker and once on the calling thread (each call takes its
  /// work from a counter the job shares), and returns when all have returned; then rethrows
  /// the first exception any of them threw. One run() at a time: concurrent callers wait
  /// their turn; a run() from inside a job runs `job` on that thread alone.
  void run(const std::function<void()>& job);

 private:
  void work_loop();

  std::vector<std::thread> workers_;
  std::mutex run_mutex_;  // one run() at a time
  std::mutex mutex_;      // guards the fields below
  std::condition_variable wake_, finished_;
  const std::function<void()>* job_ = nullptr;
  std::uint64_t generation_ = 0;  // bumped by each run(): tells the workers there is a job
  int busy_ = 0;                  // workers still inside the current job
  std::exception_ptr error_;      // the first a worker threw in the current job
  bool stop_ = false;
};

}  // namespace soilpen::detail
