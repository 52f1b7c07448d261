#pragma once
// A fixed pool for the Sifter's data-parallel loops: created once (threads - 1 workers; the caller is worker 0),
// then run() hands every worker one contiguous, fixed share of the tasks and waits. Shares depend only on the task
// count and the pool size, and each task writes only its own outputs, so results are identical for any pool size.
// No allocation per run().
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

namespace rangesift::sift {

class WorkerPool {
 public:
  explicit WorkerPool(int threads);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  [[nodiscard]] int size() const noexcept { return static_cast<int>(workers_.size()) + 1; }

  // Calls f(worker, begin, end) once per worker with its share [begin, end) of [0, tasks).
  template <class F>
  void run(int tasks, F& f) {
    run_erased(
        tasks, [](void* ctx, int worker, int begin, int end) { (*static_cast<F*>(ctx))(worker, begin, end); }, &f);
  }

 private:
  using Fn = void (*)(void* ctx, int worker, int begin, int end);
  void run_erased(int tasks, Fn fn, void* ctx);
  void work(int worker);

  std::vector<std::jthread> workers_;
  std::mutex mutex_;
  std::condition_variable start_, done_;
  std::uint64_t generation_ = 0;
  int pending_ = 0;
  bool stop_ = false;
  Fn fn_ = nullptr;
  void* ctx_ = nullptr;
  int tasks_ = 0;
};

}  // namespace rangesift::sift
