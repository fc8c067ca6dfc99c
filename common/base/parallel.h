// A fixed pool of worker threads for data-parallel loops.
//
// ParallelFor(n, fn) calls fn(i) for every i in [0, n) and returns when all
// are done. Work is handed out in index order from a shared counter; callers
// that need deterministic results must make fn(i) depend on i only (never on
// which thread runs it). fn must not throw.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace shoal {

class ThreadPool {
 public:
  // threads <= 0: one per hardware core. threads == 1: runs on the caller.
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return static_cast<int>(workers_.size()) + 1; }
  void ParallelFor(size_t n, const std::function<void(size_t)>& fn);

 private:
  void WorkerLoop();
  void RunShare();

  std::vector<std::thread> workers_;
  std::mutex mu_;
  std::condition_variable start_cv_, done_cv_;
  const std::function<void(size_t)>* job_ = nullptr;
  size_t job_size_ = 0;
  size_t next_ = 0;
  size_t finished_ = 0;
  int busy_ = 0;
  unsigned generation_ = 0;
  bool quit_ = false;
};

}  // namespace shoal
