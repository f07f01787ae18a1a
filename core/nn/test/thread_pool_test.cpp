#include <onsac/nn/thread_pool.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

namespace nn = onsac::nn;
using nn::Index;

namespace {

TEST(ThreadPool, SizeCountsTheCallerAndDefaultsToAllCores) {
  EXPECT_EQ(nn::ThreadPool(1).size(), 1);
  EXPECT_EQ(nn::ThreadPool(3).size(), 3);
  EXPECT_EQ(nn::ThreadPool(0).size(), nn::ThreadPool::hardware_threads());
  EXPECT_GE(nn::ThreadPool::hardware_threads(), 1);
}

TEST(ThreadPool, EveryTaskRunsExactlyOnceWithAValidWorkerId) {
  for (int threads : {1, 2, 3, 5}) {
    nn::ThreadPool pool(threads, /*spin_us=*/threads == 3 ? 0 : 100);
    for (Index n : {0, 1, 2, 7, 64, 1000}) {
      std::vector<std::atomic<int>> hits(static_cast<std::size_t>(n));
      std::atomic<int> bad_worker{0};
      auto f = [&](Index t, int w) {
        hits[static_cast<std::size_t>(t)].fetch_add(1);
        if (w < 0 || w >= pool.size()) bad_worker.fetch_add(1);
      };
      pool.parallel_for(n, f);
      for (Index t = 0; t < n; ++t) ASSERT_EQ(hits[static_cast<std::size_t>(t)].load(), 1);
      EXPECT_EQ(bad_worker.load(), 0);
    }
  }
}

TEST(ThreadPool, WorkersReallyRunTasksInParallel) {
  // Two tasks that can only finish when both run at the same time (each waits for the other).
  nn::ThreadPool pool(2);
  std::atomic<int> arrived{0};
  std::atomic<bool> distinct{false};
  std::atomic<int> first_worker{-1};
  auto f = [&](Index, int w) {
    int expected = -1;
    if (!first_worker.compare_exchange_strong(expected, w) && expected != w) distinct = true;
    arrived.fetch_add(1);
    // Bounded, so that a pool running the two tasks one after the other fails instead of hanging.
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (arrived.load() < 2 && std::chrono::steady_clock::now() < give_up)
      std::this_thread::yield();
  };
  pool.parallel_for(2, f);
  EXPECT_EQ(arrived.load(), 2);
  EXPECT_TRUE(distinct.load());
}

TEST(ThreadPool, ManySmallJobsSeeTheirOwnData) {
  nn::ThreadPool pool(2, /*spin_us=*/20);
  std::vector<long> out(16);
  for (long job = 0; job < 3000; ++job) {
    auto f = [&](Index t, int) { out[static_cast<std::size_t>(t)] = job * 100 + t; };
    pool.parallel_for(16, f);
    for (Index t = 0; t < 16; ++t) ASSERT_EQ(out[static_cast<std::size_t>(t)], job * 100 + t);
    if (job % 500 == 0)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));  // let workers sleep
  }
}

TEST(ThreadPool, NestedCallsRunSeriallyInsideTheTask) {
  nn::ThreadPool pool(2);
  std::vector<std::atomic<int>> hits(8 * 8);
  auto outer = [&](Index i, int) {
    auto inner = [&](Index j, int w) {
      EXPECT_EQ(w, 0);  // a nested call runs on the calling thread
      hits[static_cast<std::size_t>(i * 8 + j)].fetch_add(1);
    };
    pool.parallel_for(8, inner);
  };
  pool.parallel_for(8, outer);
  for (auto& h : hits) EXPECT_EQ(h.load(), 1);
}

TEST(ThreadPool, NullPoolRunsSeriallyInOrder) {
  std::vector<Index> order;
  nn::parallel_for(nullptr, 5, [&](Index t, int w) {
    EXPECT_EQ(w, 0);
    order.push_back(t);
  });
  EXPECT_EQ(order, (std::vector<Index>{0, 1, 2, 3, 4}));
  EXPECT_EQ(nn::pool_size(nullptr), 1);
}

// contiguous_owner: worker w gets items [ceil(w n / nw), ceil((w + 1) n / nw)), a contiguous,
// increasing, balanced (sizes differ by at most one) cover of [0, n).
TEST(ThreadPool, ContiguousOwnersCoverTheItemsInBalancedRanges) {
  for (int nw : {1, 2, 3, 4, 7})
    for (Index n : {1, 2, 5, 8, 13, 40}) {
      std::vector<Index> count(static_cast<std::size_t>(nw), 0);
      int prev = 0;
      for (Index p = 0; p < n; ++p) {
        const int w = nn::contiguous_owner(p, n, nw);
        ASSERT_GE(w, prev) << nw << " " << n;
        ASSERT_LT(w, nw);
        prev = w;
        ++count[static_cast<std::size_t>(w)];
      }
      const auto [lo, hi] = std::minmax_element(count.begin(), count.end());
      EXPECT_LE(*hi - *lo, 1) << nw << " " << n;
      EXPECT_EQ(nn::contiguous_owner(0, n, nw), 0);
    }
}

// owner_plan: entry t (worker t % nw's task) lists that worker's items in increasing order, every
// item exactly once, -1 only after a worker's last item, and the plan no longer than nw times the
// busiest worker's count.
TEST(ThreadPool, OwnerPlanGivesEveryItemToItsOwnerInOrder) {
  const Index n = 23;
  const int nw = 3;
  auto owner = [](Index i) { return static_cast<int>((i * i + 1) % 3); };
  std::vector<Index> tasks;
  nn::owner_plan(n, nw, owner, tasks);
  std::vector<Index> count(nw, 0);
  for (Index i = 0; i < n; ++i) ++count[static_cast<std::size_t>(owner(i))];
  ASSERT_EQ(static_cast<Index>(tasks.size()), nw * *std::max_element(count.begin(), count.end()));
  std::vector<int> seen(n, 0);
  for (int w = 0; w < nw; ++w) {
    Index last = -1;
    bool padding = false;
    for (std::size_t t = static_cast<std::size_t>(w); t < tasks.size(); t += nw) {
      if (tasks[t] < 0) {
        padding = true;
        continue;
      }
      EXPECT_FALSE(padding) << "an item after padding, worker " << w;
      EXPECT_EQ(owner(tasks[t]), w);
      EXPECT_GT(tasks[t], last);
      last = tasks[t];
      ++seen[static_cast<std::size_t>(tasks[t])];
    }
  }
  for (Index i = 0; i < n; ++i) EXPECT_EQ(seen[static_cast<std::size_t>(i)], 1) << i;
  // A second plan into the same vector replaces the first (here: everything to worker 1).
  nn::owner_plan(
      4, 2, [](Index) { return 1; }, tasks);
  EXPECT_EQ(tasks, (std::vector<Index>{-1, 0, -1, 1, -1, 2, -1, 3}));
}

}  // namespace
