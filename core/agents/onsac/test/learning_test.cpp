// ON-SAC learns: InvertedPendulum-v5 from scratch to a clearly-better-than-random evaluation
// return within a small budget (spec §9: a prototype reached 1000 in about 30k env steps with
// N_u = 500). A random policy keeps the pole up for about 5-10 steps; the test asks the
// stochastic policy for a mean return of at least kThreshold over 10 evaluation episodes.
#include "test_support.hpp"

#include <onsac/train/trainer.hpp>

namespace onsac::agents::test {
namespace {

constexpr double kThreshold = 300.0;

TEST(Learning, InvertedPendulumFarBeyondRandom) {
  const std::string cfg =
      "[agent]\n"
      "critic_updates = 250\n"
      "warmup_steps = 2000\n"
      "update_after = 2000\n"
      "actor_hidden = [64, 64]\n"
      "critic_hidden = [64, 64]\n"
      "threads = 2\n";
  auto a = make_agent(cfg, "InvertedPendulum-v5", 1);
  auto eval_env = make_env("InvertedPendulum-v5");
  eval_env->seed(12345);
  Rng rng(777);
  const train::EvalResult before = train::evaluate(a->policy(), *eval_env, 10, false, rng);

  std::vector<double> m(a->metric_names().size());
  double best = 0;
  while (a->env_steps() < 60'000) {
    a->iterate(m);
    if (a->env_steps() >= 5'000 && a->iterations() % 5 == 0) {
      const train::EvalResult r = train::evaluate(a->policy(), *eval_env, 10, false, rng);
      best = std::max(best, r.return_mean);
      std::printf("iteration %3llu  env steps %6llu  train %7.1f  eval %7.1f  alpha %.2e\n",
                  static_cast<unsigned long long>(a->iterations()),
                  static_cast<unsigned long long>(a->env_steps()), m[0], r.return_mean, a->alpha());
      if (best >= kThreshold) break;
    }
  }
  EXPECT_LT(before.return_mean, 50.0);
  EXPECT_GE(best, kThreshold);
}

}  // namespace
}  // namespace onsac::agents::test
