// A small persistent thread pool for the network kernels.
//
// run(n, fn, ctx) calls fn(ctx, task, worker) once for every task in [0, n), spread over the
// calling thread (worker 0) and the pool's threads (workers 1..size()-1), and returns when all
// tasks are done. Task t belongs to worker t % size(): each worker runs its own tasks in increasing
// order (so the same columns stay on the same core from one call to the next), then helps with the
// others' remaining tasks, so which thread runs a task can still depend on timing. The network code
// makes every task write a disjoint part of the output with a fixed sequence of floating-point
// operations, so results are bitwise identical whatever the thread count or timing.
//
// run() allocates nothing, takes no std::function and may be called from one thread at a time
// (calls from several threads are serialised). A call made from inside a task runs serially.
// Idle workers spin for a short while (spin_us) and then sleep on a futex (std::atomic::wait).
#pragma once

#include <onsac/nn/types.hpp>

#include <algorithm>
#include <memory>
#include <vector>

namespace onsac::nn {

class ThreadPool {
 public:
  using TaskFn = void (*)(void* ctx, Index task, int worker);

  // threads: total number of threads including the caller; 0 means all hardware threads.
  explicit ThreadPool(int threads = 0, int spin_us = 100);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  // Number of threads that run tasks, the caller included (>= 1).
  int size() const noexcept;

  void run(Index n_tasks, TaskFn fn, void* ctx) noexcept;

  // f(task, worker) for every task; f is called by reference (no copy, no allocation).
  template <class F>
  void parallel_for(Index n_tasks, F& f) noexcept {
    run(
        n_tasks, [](void* c, Index t, int w) { (*static_cast<F*>(c))(t, w); }, &f);
  }

  // The number of hardware threads (at least 1).
  static int hardware_threads() noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Runs f(task, worker) for every task on `pool`, or serially on the caller when pool is null.
template <class F>
void parallel_for(ThreadPool* pool, Index n_tasks, F&& f) noexcept {
  if (pool == nullptr || n_tasks <= 1) {
    for (Index t = 0; t < n_tasks; ++t) f(t, 0);
    return;
  }
  pool->parallel_for(n_tasks, f);
}

// Number of workers parallel_for(pool, ...) may use.
inline int pool_size(const ThreadPool* pool) noexcept { return pool ? pool->size() : 1; }

// Worker of item p when n items are shared out among nw workers in contiguous, balanced ranges:
// worker w gets items [ceil(w n / nw), ceil((w + 1) n / nw)).
inline int contiguous_owner(Index p, Index n, int nw) noexcept {
  return static_cast<int>(p * nw / n);
}

// A task list for parallel_for that hands each item i in [0, n_items) to worker owner(i) (in
// [0, nw)), each worker's items in increasing order: entry t of `tasks` (the task that belongs to
// worker t % nw) is an item, or -1 where that worker has fewer items than the busiest one (nothing
// to do). O(nw * n_items) calls of owner; allocates only when `tasks` must grow, so build plans
// once per shape, not per call.
template <class Owner>
void owner_plan(Index n_items, int nw, Owner&& owner, std::vector<Index>& tasks) {
  Index longest = 0;
  for (int w = 0; w < nw; ++w) {
    Index count = 0;
    for (Index i = 0; i < n_items; ++i) count += owner(i) == w;
    longest = std::max(longest, count);
  }
  tasks.assign(static_cast<std::size_t>(nw * longest), -1);
  for (int w = 0; w < nw; ++w) {
    Index j = 0;
    for (Index i = 0; i < n_items; ++i)
      if (owner(i) == w) tasks[static_cast<std::size_t>(j++ * nw + w)] = i;
  }
}

}  // namespace onsac::nn
