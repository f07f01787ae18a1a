#include <onsac/nn/thread_pool.hpp>

#include <gtest/gtest.h>

#include <atomic>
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
    while (arrived.load() < 2) std::this_thread::yield();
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

}  // namespace
