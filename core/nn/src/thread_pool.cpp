#include <onsac/nn/thread_pool.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define ONSAC_NN_PAUSE() _mm_pause()
#else
#define ONSAC_NN_PAUSE() ((void)0)
#endif

namespace onsac::nn {

namespace {
thread_local bool t_inside_task = false;
}

struct ThreadPool::Impl {
  int spin_us = 100;
  std::vector<std::thread> threads;
  std::mutex caller_mutex;  // one run() at a time

  // The current job (written by the caller before `epoch` is bumped). Task t belongs to worker
  // t % size(); worker w's j-th task is w + j * size(), taken through counters[w].
  TaskFn fn = nullptr;
  void* ctx = nullptr;
  Index n_tasks = 0;
  struct alignas(64) Counter {
    std::atomic<Index> next{0};
  };
  std::unique_ptr<Counter[]> counters;
  int size = 1;
  std::atomic<int> pending{0};

  std::atomic<std::uint32_t> epoch{0};
  std::atomic<int> sleepers{0};
  std::atomic<bool> stop{false};

  // Own tasks first, in order (a thread keeps the same columns across calls: cache locality),
  // then the remaining tasks of the others (load balance when a thread is slow or descheduled).
  void work(int worker) noexcept {
    t_inside_task = true;
    for (int d = 0; d < size; ++d) {
      const int owner = (worker + d) % size;
      const Index count = (n_tasks - owner + size - 1) / size;
      for (;;) {
        const Index j = counters[owner].next.fetch_add(1, std::memory_order_relaxed);
        if (j >= count) break;
        fn(ctx, owner + j * size, worker);
      }
    }
    t_inside_task = false;
  }

  void worker_loop(int worker) noexcept {
    std::uint32_t seen = 0;
    for (;;) {
      // Spin for a while, then sleep until the epoch changes.
      std::uint32_t e = epoch.load(std::memory_order_acquire);
      if (e == seen) {
        const auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(spin_us);
        for (int i = 0;; ++i) {
          ONSAC_NN_PAUSE();
          e = epoch.load(std::memory_order_acquire);
          if (e != seen) break;
          if ((i & 63) == 63 && std::chrono::steady_clock::now() >= until) {
            sleepers.fetch_add(1, std::memory_order_seq_cst);
            epoch.wait(seen, std::memory_order_seq_cst);
            sleepers.fetch_sub(1, std::memory_order_seq_cst);
            e = epoch.load(std::memory_order_acquire);
            if (e != seen) break;
            i = 0;
          }
        }
      }
      seen = e;
      if (stop.load(std::memory_order_acquire)) return;
      work(worker);
      pending.fetch_sub(1, std::memory_order_acq_rel);
    }
  }
};

int ThreadPool::hardware_threads() noexcept {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}

ThreadPool::ThreadPool(int threads, int spin_us) : impl_(std::make_unique<Impl>()) {
  if (threads <= 0) threads = hardware_threads();
  impl_->spin_us = std::max(0, spin_us);
  impl_->size = threads;
  impl_->counters = std::make_unique<Impl::Counter[]>(static_cast<std::size_t>(threads));
  impl_->threads.reserve(static_cast<std::size_t>(threads - 1));
  for (int w = 1; w < threads; ++w)
    impl_->threads.emplace_back([this, w] { impl_->worker_loop(w); });
}

ThreadPool::~ThreadPool() {
  impl_->stop.store(true, std::memory_order_release);
  impl_->epoch.fetch_add(1, std::memory_order_seq_cst);
  impl_->epoch.notify_all();
  for (auto& t : impl_->threads) t.join();
}

int ThreadPool::size() const noexcept { return static_cast<int>(impl_->threads.size()) + 1; }

void ThreadPool::run(Index n_tasks, TaskFn fn, void* ctx) noexcept {
  if (n_tasks <= 0) return;
  if (n_tasks == 1 || impl_->threads.empty() || t_inside_task) {
    const bool was_inside = t_inside_task;
    t_inside_task = true;
    for (Index t = 0; t < n_tasks; ++t) fn(ctx, t, 0);
    t_inside_task = was_inside;
    return;
  }
  std::lock_guard<std::mutex> lock(impl_->caller_mutex);
  Impl& p = *impl_;
  p.fn = fn;
  p.ctx = ctx;
  p.n_tasks = n_tasks;
  for (int w = 0; w < p.size; ++w) p.counters[w].next.store(0, std::memory_order_relaxed);
  p.pending.store(static_cast<int>(p.threads.size()), std::memory_order_relaxed);
  p.epoch.fetch_add(1, std::memory_order_seq_cst);  // publishes the job
  if (p.sleepers.load(std::memory_order_seq_cst) > 0) p.epoch.notify_all();
  p.work(0);
  for (int i = 0; p.pending.load(std::memory_order_acquire) != 0; ++i) {
    if (i < 4096) {
      ONSAC_NN_PAUSE();
    } else {
      std::this_thread::yield();
    }
  }
}

}  // namespace onsac::nn
