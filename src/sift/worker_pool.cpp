#include "sift/worker_pool.hpp"

namespace rangesift::sift {

namespace {
void share(int tasks, int workers, int w, int& begin, int& end) {
  begin = static_cast<int>(static_cast<long long>(tasks) * w / workers);
  end = static_cast<int>(static_cast<long long>(tasks) * (w + 1) / workers);
}
}  // namespace

WorkerPool::WorkerPool(int threads) {
  for (int w = 1; w < threads; ++w) workers_.emplace_back([this, w] { work(w); });
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  start_.notify_all();
  workers_.clear();  // joins
}

void WorkerPool::run_erased(int tasks, Fn fn, void* ctx) {
  if (workers_.empty() || tasks <= 1) {
    fn(ctx, 0, 0, tasks);
    return;
  }
  {
    std::lock_guard lock(mutex_);
    fn_ = fn;
    ctx_ = ctx;
    tasks_ = tasks;
    pending_ = static_cast<int>(workers_.size());
    ++generation_;
  }
  start_.notify_all();
  int begin = 0, end = 0;
  share(tasks, size(), 0, begin, end);
  fn(ctx, 0, begin, end);
  std::unique_lock lock(mutex_);
  done_.wait(lock, [this] { return pending_ == 0; });
}

void WorkerPool::work(int worker) {
  std::uint64_t seen = 0;
  for (;;) {
    Fn fn = nullptr;
    void* ctx = nullptr;
    int tasks = 0;
    {
      std::unique_lock lock(mutex_);
      start_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      fn = fn_;
      ctx = ctx_;
      tasks = tasks_;
    }
    int begin = 0, end = 0;
    share(tasks, size(), worker, begin, end);
    if (begin < end) fn(ctx, worker, begin, end);
    {
      std::lock_guard lock(mutex_);
      --pending_;
    }
    done_.notify_one();
  }
}

}  // namespace rangesift::sift
