// Wall time of the pieces of one ON-SAC iteration with the reference settings (K = 5 critics
// 2x256 tanh + LayerNorm, batch 256, actor 2x256, 10 samples per state), on a real task:
//   collect:  env steps with the stochastic policy (actor forward + physics), per step
//   critic:   critic_update() (minibatch gather, a' sample, one 2B-column ensemble forward,
//             targets, backward, gradient norm, Adam step), per update and per 1000 updates
//   actor:    actor_update() on |D| = 5000 states x 10 samples (plus the temperature step)
//   iteration (estimate): 5000 collected steps + 5000 critic updates + one actor step
// Times are medians over blocks. Usage:
//   onsac_agent_onsac_bench [--task Hopper-v5] [--threads N] [--updates 1000] [--blocks 10]
//   onsac_agent_onsac_bench --task HalfCheetah-v5 --iterations 2  (also real iterate() calls:
//                                                                  5 x 1000-step episodes)
// Output: one JSON object per line.
#include "mujoco_physics.hpp"

#include <onsac/agents/onsac/agent.hpp>
#include <onsac/agents/onsac/onsac.hpp>
#include <onsac/common/timing.hpp>
#include <onsac/config/binding.hpp>
#include <onsac/config/document.hpp>
#include <onsac/env/resources.hpp>
#include <onsac/plugin_host/registry.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace {

using namespace onsac;
using timing::Clock;
using timing::median;

struct Sections {
  config::RawTable agent;
  template <class V>
  void visit(V& v) {
    v("agent", agent, "");
  }
};

std::unique_ptr<agents::OnsacAgent> make(const std::string& task, const std::string& agent_toml,
                                         const host::PluginRegistry& registry) {
  const config::Document doc = config::Document::parse("[agent]\n" + agent_toml, "bench");
  train::AlgorithmContext ctx;
  ctx.agent = config::read<Sections>(doc).agent;
  ctx.plugins = const_cast<host::PluginRegistry*>(&registry);
  ctx.seed = 1;
  ctx.make_env = [task] {
    const env::TaskParams p = env::default_task_params(task);
    return std::make_unique<env::Env>(
        std::make_shared<mujoco::MujocoPhysics>(env::model_path(p, ".").string()),
        env::make_task(p), 0);
  };
  auto algo = agents::make_onsac(ctx);
  return std::unique_ptr<agents::OnsacAgent>(static_cast<agents::OnsacAgent*>(algo.release()));
}

}  // namespace

int main(int argc, char** argv) {
  std::string task = "Hopper-v5";
  int threads = 1, updates = 1000, blocks = 10, iterations = 0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--task")
      task = v;
    else if (k == "--threads")
      threads = std::atoi(v.c_str());
    else if (k == "--updates")
      updates = std::atoi(v.c_str());
    else if (k == "--blocks")
      blocks = std::atoi(v.c_str());
    else if (k == "--iterations")
      iterations = std::atoi(v.c_str());
    else {
      std::fprintf(stderr, "unknown option %s\n", k.c_str());
      return 2;
    }
  }
  const host::PluginRegistry registry(host::search_path());
  const std::string th = "threads = " + std::to_string(threads) + "\n";

  // Policy-driven collection with no updates until the replay holds 10k transitions.
  auto a = make(task, "warmup_steps = 0\nupdate_after = 1000000000000\n" + th, registry);
  std::vector<double> m(a->metric_names().size());
  double t_collect = 0;
  while (std::as_const(*a).replay().size() < 10'000) {
    const auto t0 = Clock::now();
    a->iterate(m);
    t_collect += timing::seconds_since(t0);
  }
  const double us_step = 1e6 * t_collect / static_cast<double>(a->env_steps());
  std::printf(
      "{\"bench\":\"onsac_collect\",\"task\":\"%s\",\"threads\":%d,\"steps\":%llu,"
      "\"us_per_step\":%.2f}\n",
      task.c_str(), threads, static_cast<unsigned long long>(a->env_steps()), us_step);

  // Critic updates, from the start of a critic phase (no memoized next-action heads; see
  // `onsac bench critic` for a whole phase on a full replay buffer).
  a->start_critic_phase();
  std::vector<double> per, cpu;
  for (int b = 0; b < blocks; ++b) {
    const auto t0 = Clock::now();
    const double c0 = timing::process_cpu_seconds();
    for (int u = 0; u < updates / blocks; ++u) a->critic_update();
    per.push_back(timing::seconds_since(t0) / (updates / blocks));
    cpu.push_back((timing::process_cpu_seconds() - c0) / (updates / blocks));
  }
  const double ms_update = 1e3 * median(per);
  // The optimizer's share: the critic optimizer alone on the ensemble's parameters.
  std::vector<double> opt;
  {
    auto& o = *a->optimizers().critic;
    std::vector<float> p(a->critics().params().begin(), a->critics().params().end());
    const std::vector<float> g(a->critics().grads().begin(), a->critics().grads().end());
    for (int b = 0; b < blocks; ++b) {
      const auto t0 = Clock::now();
      for (int u = 0; u < 20; ++u) o.step(p.data(), g.data());
      opt.push_back(timing::seconds_since(t0) / 20);
    }
  }
  std::printf(
      "{\"bench\":\"onsac_critic_update\",\"task\":\"%s\",\"threads\":%d,\"updates\":%d,"
      "\"ms_per_update_median\":%.3f,\"ms_per_update_min\":%.3f,\"cpu_ms_per_update_median\":%.3f,"
      "\"s_per_1k_updates\":%.3f,\"optimizer_ms_median\":%.3f,\"critic_params\":%zu}\n",
      task.c_str(), threads, updates, ms_update, 1e3 * *std::min_element(per.begin(), per.end()),
      1e3 * median(cpu), ms_update, 1e3 * median(opt), a->critics().params().size());

  // Actor step on 5000 states of the replay.
  const auto& rb = std::as_const(*a).replay();
  const std::size_t S = 5000, O = rb.obs_dim();
  nn::Matrix<float> obs(static_cast<nn::Index>(O), static_cast<nn::Index>(S));
  std::vector<float> w(S), mk(S, 1.0f);
  for (std::size_t s = 0; s < S; ++s) {
    std::memcpy(obs.col(static_cast<nn::Index>(s)).data(), rb.obs(s), O * sizeof(float));
    w[s] =
        static_cast<float>(agents::state_weight(static_cast<std::int64_t>(s % 1000), 0.995, true));
  }
  a->set_actor_batch(obs, w, mk);
  per.clear();
  for (int b = 0; b < 3; ++b) {
    const auto t0 = Clock::now();
    a->actor_update();
    per.push_back(timing::seconds_since(t0));
  }
  const double s_actor = median(per);
  std::printf(
      "{\"bench\":\"onsac_actor_step\",\"task\":\"%s\",\"threads\":%d,\"states\":%zu,"
      "\"samples\":%zu,\"s_median\":%.3f}\n",
      task.c_str(), threads, S, S * 10, s_actor);
  std::printf(
      "{\"bench\":\"onsac_iteration_estimate\",\"task\":\"%s\",\"threads\":%d,"
      "\"collect_s\":%.2f,\"critic_s\":%.2f,\"actor_s\":%.2f,\"total_s\":%.2f}\n",
      task.c_str(), threads, 5000 * us_step * 1e-6, 5 * ms_update, s_actor,
      5000 * us_step * 1e-6 + 5 * ms_update + s_actor);

  // Real iterations (reference settings, past the warm-up).
  if (iterations > 0) {
    auto b = make(task, "warmup_steps = 0\nupdate_after = 0\n" + th, registry);
    std::vector<double> mb(b->metric_names().size());
    for (int i = 0; i < iterations; ++i) {
      const auto t0 = Clock::now();
      b->iterate(mb);
      const double s = timing::seconds_since(t0);
      auto col = [&](const char* n) {
        const auto names = b->metric_names();
        return mb[static_cast<std::size_t>(std::find(names.begin(), names.end(), n) -
                                           names.begin())];
      };
      std::printf(
          "{\"bench\":\"onsac_iteration\",\"task\":\"%s\",\"threads\":%d,\"env_steps\":%.0f,"
          "\"critic_updates\":%.0f,\"s\":%.2f,\"collect_s\":%.2f,\"critic_s\":%.2f,"
          "\"actor_s\":%.2f}\n",
          task.c_str(), threads, col("train_length") * col("train_episodes"), col("critic_updates"),
          s, col("time_collect"), col("time_critic"), col("time_actor"));
    }
  }
  return 0;
}
