// The hot loops allocate nothing: after a first iteration has sized everything, the critic step,
// the actor step and the collection of episodes (beyond the environment's own reset) call malloc
// zero times. Counted by interposing
// the C allocator of this executable (operator new and Eigen's aligned_malloc both end in malloc),
// on every thread (the network thread pool included). Not built with the sanitizers, which
// interpose the allocator themselves.
#include "test_support.hpp"

#include <atomic>
#include <cstddef>

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);
}

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
void count() {
  if (g_counting.load(std::memory_order_relaxed))
    g_allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

extern "C" {
void* malloc(std::size_t n) {
  count();
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  count();
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  count();
  return __libc_realloc(p, n);
}
void* memalign(std::size_t al, std::size_t n) {
  count();
  return __libc_memalign(al, n);
}
void* aligned_alloc(std::size_t al, std::size_t n) {
  count();
  return __libc_memalign(al, n);
}
int posix_memalign(void** out, std::size_t al, std::size_t n) {
  count();
  *out = __libc_memalign(al, n);
  return *out ? 0 : 12;
}
void free(void* p) { __libc_free(p); }
}

namespace onsac::agents::test {
namespace {

long allocations_during(const std::function<void()>& f) {
  g_allocations = 0;
  g_counting = true;
  f();
  g_counting = false;
  return g_allocations.load();
}

class NoAllocation : public ::testing::TestWithParam<std::string> {};

TEST_P(NoAllocation, InTheCriticStepTheActorStepAndCollection) {
  auto a = make_agent(small_config("batch_size = 64\n" + GetParam()), "Hopper-v5");
  std::vector<double> m(a->metric_names().size());
  a->iterate(m);
  a->iterate(m);  // past the warm-up: every phase has run once
  ASSERT_GT(a->critic_updates_done(), 0u);
  // The counter works at all.
  EXPECT_GT(allocations_during([] { std::vector<int> v(1000); }), 0);
  EXPECT_EQ(allocations_during([&] {
              for (int i = 0; i < 20; ++i) a->critic_update();
            }),
            0);
  a->collect();
  a->actor_update();  // D of this size has been seen before: sized
  EXPECT_EQ(allocations_during([&] { a->actor_update(); }), 0);
  // Collection adds nothing to what the environment itself allocates (Env::reset builds a small
  // vector per episode at the time of writing; its steps allocate nothing).
  std::vector<double> obs(a->env().observation_size());
  const long per_reset = allocations_during([&] { a->env().reset(obs); });
  EXPECT_EQ(allocations_during([&] { a->collect(); }),
            per_reset * a->config().episodes_per_iteration);
}

// Critic by critic on each thread (self targets, or any with target networks; batch 64 = two
// column chunks, so that on two threads one of the 3 critics is split between them), and the
// whole-ensemble critic step (min targets without target networks, independent minibatches).
INSTANTIATE_TEST_SUITE_P(
    Variants, NoAllocation,
    ::testing::Values("threads = 2\n", "threads = 2\nindependent_minibatches = true\n",
                      "threads = 2\ntarget_network = true\ncritic_target = \"min\"\n",
                      "threads = 1\n", "threads = 1\ntarget_network = true\n",
                      "threads = 1\ncritic_target = \"min\"\n",
                      "threads = 2\ncritic_target = \"min\"\n"),
    [](const auto& i) { return "variant" + std::to_string(i.index); });

}  // namespace
}  // namespace onsac::agents::test
