// Forward and backward allocate nothing in the steady state. This executable is linked against a
// copy of the library built with EIGEN_RUNTIME_NO_MALLOC and assertions on, so any Eigen heap
// allocation aborts while Eigen::internal::set_is_malloc_allowed(false) is in force; and the global
// operator new is replaced by a counting one, so any std container allocation is counted.
#include <onsac/nn/ensemble.hpp>
#include <onsac/nn/policy.hpp>

#include "nn_test_util.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"  // replacement new/delete pair malloc/free
#endif
void* operator new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace nn = onsac::nn;
using nn::Index;
using nn::Matrix;
namespace t = onsac::nn::test;

namespace {

// Both detectors work: an Eigen allocation aborts, a std::vector allocation is counted.
TEST(SteadyState, DetectorsAreArmed) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_DEATH(
      {
        Eigen::internal::set_is_malloc_allowed(false);
        Eigen::MatrixXf m(64, 64);
        m.setZero();
      },
      "heap allocation is forbidden");
  g_allocations = 0;
  g_counting = true;
  std::vector<int>* v = new std::vector<int>(10);
  g_counting = false;
  delete v;
  EXPECT_EQ(g_allocations.load(), 2);
}

struct Step {
  static constexpr Index kObs = 11, kAct = 3, kIn = kObs + kAct, K = 5, B = 256, S = 300, R = 10;
  nn::ThreadPool pool{2};
  nn::Ensemble<float> critics;
  nn::TanhGaussianPolicy<float> actor;
  nn::DiagonalGaussian<float> diag{kAct};
  Matrix<float> X, next_obs, eps, r, m, dQ, obs, eps_actor, Xa, dQa, dXa, dA, dLogp, mu, act, lp,
      dmu, ls, dls;
  std::vector<float> losses = std::vector<float>(K);

  static nn::MlpSpec critic_spec() {
    nn::MlpSpec s;
    s.input_dim = kIn;
    s.hidden = {256, 256};
    s.output_dim = 1;
    s.layer_norm = true;
    return s;
  }
  static nn::PolicySpec actor_spec() {
    nn::PolicySpec s;
    s.obs_dim = kObs;
    s.action_dim = kAct;
    s.layer_norm = true;
    return s;
  }
  Step() : critics(critic_spec(), K, &pool), actor(actor_spec(), &pool) {
    onsac::Rng rng(1);
    critics.init(rng);
    actor.init(rng);
    critics.reserve(2 * B);
    actor.reserve(S, S * R);
    diag.reserve(B);
    X = t::random_matrix<float>(kIn, 2 * B, rng);
    next_obs = t::random_matrix<float>(kObs, B, rng);
    eps = t::random_matrix<float>(kAct, B, rng);
    r = t::random_matrix<float>(1, B, rng);
    m = Matrix<float>::Ones(1, B);
    dQ.resize(K, B);
    obs = t::random_matrix<float>(kObs, S, rng);
    eps_actor = t::random_matrix<float>(kAct, S * R, rng);
    Xa.resize(kIn, 2 * B);
    dQa = Matrix<float>::Constant(K, 2 * B, -1.f / (K * S * R));
    dXa.resize(kIn, 2 * B);
    dA.resize(kAct, S * R);
    dLogp = Matrix<float>::Constant(1, S * R, 0.01f / (S * R));
    mu = t::random_matrix<float>(kAct, B, rng);
    act = t::random_matrix<float>(kAct, B, rng);
    lp.resize(1, B);
    dmu.resize(kAct, B);
    ls = Matrix<float>::Constant(kAct, 1, -0.5f);
    dls.resize(kAct, 1);
  }

  // One critic step and one actor step, as ON-SAC runs them.
  void run() {
    actor.sample(next_obs, eps);
    X.block(kObs, B, kAct, B) = actor.actions();
    const auto q = critics.forward(X);
    nn::self_bootstrap_mse<float>(q, r, m, actor.log_prob(), 0.99f, 0.1f, dQ, losses);
    critics.backward(dQ, nn::GradMode::overwrite);

    actor.sample(obs, eps_actor, R);
    const auto a = actor.actions();
    const Index N = S * R, chunk = 2 * B;
    for (Index c0 = 0; c0 < N; c0 += chunk) {
      const Index nc = std::min(chunk, N - c0);
      for (Index j = 0; j < nc; ++j) {
        Xa.col(j).head(kObs) = obs.col((c0 + j) / R);
        Xa.col(j).tail(kAct) = a.col(c0 + j);
      }
      critics.forward(Xa.leftCols(nc));
      critics.backward(dQa.leftCols(nc), nn::GradMode::skip, dXa.leftCols(nc));
      dA.middleCols(c0, nc) = dXa.block(kObs, 0, kAct, nc);
    }
    actor.backward(dA, dLogp, nn::GradMode::overwrite);
    actor.mean_action(next_obs);

    diag.log_prob(mu, ls.data(), act, lp);
    diag.backward(lp, dmu, dls.data());
  }
};

TEST(SteadyState, TrainingStepsAllocateNothing) {
  Step step;
  step.run();  // warm-up: every workspace reaches its size
  const std::vector<float> before(step.critics.grads().begin(), step.critics.grads().end());
  g_allocations = 0;
  g_counting = true;
  Eigen::internal::set_is_malloc_allowed(false);
  for (int i = 0; i < 3; ++i) step.run();
  Eigen::internal::set_is_malloc_allowed(true);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  // The steps did real work (same inputs and parameters: the same gradient again).
  EXPECT_TRUE(std::equal(before.begin(), before.end(), step.critics.grads().begin()));
  EXPECT_GT(t::max_abs(step.actor.grads()), 0.0);
}

// Batches of any width up to the reserved one (ON-SAC's actor step ends on a partial chunk, the
// memoized next-action heads run on however many states were not drawn yet) allocate nothing
// either, with either work split and any kept prefix: more distinct shapes than any cache holds.
TEST(SteadyState, EveryBatchWidthUpToTheReservedOneAllocatesNothing) {
  Step step;  // reserves the workspaces for the widest batches
  // Pass 0 warms up on one and two columns only (the first calls at a new pool size size their
  // task lists, for every width up to the reserved one); pass 1 counts over all widths.
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) {
      g_allocations = 0;
      g_counting = true;
      Eigen::internal::set_is_malloc_allowed(false);
    }
    for (Index n = 1; n <= (pass == 0 ? 2 : 2 * Step::B); n += pass == 0 ? 1 : 13) {
      for (const nn::WorkSplit split : {nn::WorkSplit::members, nn::WorkSplit::columns}) {
        step.critics.forward(step.X.leftCols(n), n / 2, split);
        if (n / 2 > 0) step.critics.backward(step.dQ.leftCols(n / 2), nn::GradMode::overwrite);
        step.critics.forward(step.Xa.leftCols(n), -1, split);
        step.critics.backward(step.dQa.leftCols(n), nn::GradMode::skip, step.dXa.leftCols(n));
      }
      const Index s = std::min(n, Step::S);
      step.actor.sample(step.obs.leftCols(s), step.eps_actor.leftCols(s));
    }
  }
  Eigen::internal::set_is_malloc_allowed(true);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
}

}  // namespace
