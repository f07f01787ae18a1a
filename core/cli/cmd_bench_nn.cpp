// `onsac bench critic` and `onsac bench actor`: the two steps that dominate ON-SAC's cost, timed
// on the real agent (issue 4 §5), not on a model of it.
//
//   critic: OnsacAgent::critic_update() over one critic phase as iterate() runs it (by default
//           the reference's N_u = 5000 updates on a full replay buffer of 1e5 transitions, the
//           steady state of a run past its first 100k steps): minibatch gather from the replay
//           buffer, the next-action sample a' ~ pi(.|s') (the actor's MLP runs once per replay
//           slot per phase, agent.hpp, so the first updates of a phase cost more than the
//           last), one fused forward of the K-critic ensemble on [(s, a) | (s', a')], the
//           self-bootstrapped targets, the backward pass, the gradient norm and the critic
//           optimizer's step (the `adam` plugin). The summary gives the median over blocks and
//           the mean over the whole phase (what an iteration pays per update).
//   actor:  one OnsacAgent::actor_update() on |D| states x M samples: actor forward, the
//           reparameterised samples, the ensemble forward and backward to the actions, the pathwise
//           backward through the actor and the actor optimizer's step (the temperature step too).
//
// The agent is the one `onsac train` builds: the reference ON-SAC settings (K = 5, batch 256,
// 2x256 tanh + LayerNorm, 10 samples per state), or a config file's [agent], with --set on top.
// The replay buffer is filled first by the agent's own uniform warm-up on the task (no update
// runs during the fill). Output: one JSON line per timed block, then a summary line. Times are
// wall-clock seconds of the calling thread (the pool's threads included).
//
//   onsac bench critic [--task Hopper-v5] [--threads N] [--updates 5000] [--blocks 10]
//                      [--transitions N (default: the replay capacity)]
//   onsac bench actor  [--task Hopper-v5] [--threads N] [--states 5000] [--repeat 5]
//   ... [--config FILE] [--set key=value ...]
#include "command.hpp"
#include "run_setup.hpp"

#include <onsac/agents/onsac/agent.hpp>
#include <onsac/common/timing.hpp>
#include <onsac/config/diagnostics.hpp>
#include <onsac/config/document.hpp>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <numeric>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace onsac::cli {
namespace {

using timing::Clock;
using timing::median;
using timing::seconds_since;

struct BenchNnOptions {
  std::string task = "Hopper-v5";
  std::string config;  // optional: a config file with algorithm = "onsac"
  int threads = 1;
  std::int64_t updates = 5000;   // critic: updates in all, from the start of a critic phase
  int blocks = 10;               // critic: timed blocks (the median is over blocks)
  std::int64_t transitions = 0;  // critic: replay transitions to fill (0: the capacity)
  std::int64_t states = 5000;    // actor: |D|
  int repeat = 5;                // actor: timed steps
  std::vector<std::string> sets;
};

// The machine, for the record: CPU model and the load average when the benchmark started.
nlohmann::json machine() {
  nlohmann::json m;
  std::ifstream cpu("/proc/cpuinfo");
  for (std::string line; std::getline(cpu, line);) {
    if (line.rfind("model name", 0) == 0) {
      m["cpu"] = line.substr(line.find(':') + 2);
      break;
    }
  }
  m["hardware_threads"] = std::thread::hardware_concurrency();
  double load[3] = {0, 0, 0};
  if (getloadavg(load, 3) == 3) m["load_average"] = {load[0], load[1], load[2]};
  return m;
}

// The agent `onsac train` would build, with the replay buffer filled by the uniform warm-up.
struct Bench {
  std::unique_ptr<Job> job;
  agents::OnsacAgent* agent = nullptr;
};

// The replay buffer holds min(transitions, capacity) transitions; 0 fills it to its capacity.
Bench make_bench(const BenchNnOptions& o, std::size_t transitions) {
  std::vector<std::string> sets = o.sets;
  // Fill with the agent's uniform warm-up and never update while filling.
  sets.push_back("agent.threads=" + std::to_string(o.threads));
  sets.push_back("agent.warmup_steps=1000000000000");
  sets.push_back("agent.update_after=1000000000000");
  config::Document doc =
      o.config.empty() ? config::Document::parse(
                             "algorithm = \"onsac\"\n[env]\ntask = " + toml_string(o.task) + "\n",
                             "<onsac bench>")
                       : config::Document::load(o.config);
  const auto node = doc.root().at_path("algorithm");
  const auto* algorithm = node.as_string();
  if (!algorithm || algorithm->get() != "onsac") {
    const config::SourceLocation where =
        node ? config::location_of(node.node()->source(), doc.name())
             : config::SourceLocation{doc.name(), 0, 0};
    throw config::ConfigError(config::Diagnostic{
        where, "algorithm",
        "onsac bench critic/actor time ON-SAC's steps, but this config's algorithm is '" +
            (algorithm ? algorithm->get() : std::string("(not set)")) + "'",
        "use an ON-SAC config (algorithm = \"onsac\"), e.g. configs/onsac/hopper.toml"});
  }
  Bench b;
  b.job = prepare_job(std::move(doc), sets, {});
  b.agent = dynamic_cast<agents::OnsacAgent*>(b.job->agent.get());
  if (!b.agent) {
    throw std::runtime_error("onsac bench critic/actor: the config's algorithm is '" +
                             b.job->algorithm +
                             "'; these benchmarks time ON-SAC (algorithm = "
                             "\"onsac\")");
  }
  std::vector<double> metrics(b.agent->metric_names().size());
  const agents::ReplayBuffer& replay = std::as_const(*b.agent).replay();  // reads only
  const std::size_t fill =
      transitions == 0 ? replay.capacity() : std::min(transitions, replay.capacity());
  while (replay.size() < fill) b.agent->iterate(metrics);
  return b;
}

// The optimizer plugin of a role as resolved (the config's, or the agent's default).
std::string optimizer_plugin(const Bench& b, const std::string& role) {
  return b.job->resolved.at_path("optimizer." + role + ".plugin").value_or(std::string("?"));
}

nlohmann::json head(const char* bench, const Bench& b, const BenchNnOptions& o) {
  const auto& c = b.agent->config();
  nlohmann::json j;
  j["bench"] = bench;
  j["task"] = b.job->task_id;
  j["threads"] = o.threads;
  j["critics"] = c.critics;
  j["hidden"] = c.critic_hidden;
  j["layer_norm"] = c.layer_norm;
  return j;
}

int run_critic(const BenchNnOptions& o) {
  Bench b = make_bench(o, static_cast<std::size_t>(o.transitions));
  const auto& c = b.agent->config();
  const std::int64_t per_block = std::max<std::int64_t>(1, o.updates / o.blocks);
  for (int u = 0; u < 20; ++u) b.agent->critic_update();  // warm caches and the pool
  b.agent->start_critic_phase();
  const std::uint64_t columns0 = b.agent->next_head_forwards();
  std::vector<double> wall, cpu;
  for (int k = 0; k < o.blocks; ++k) {
    const double c0 = timing::process_cpu_seconds();
    const auto t0 = Clock::now();
    for (std::int64_t u = 0; u < per_block; ++u) b.agent->critic_update();
    wall.push_back(seconds_since(t0) / static_cast<double>(per_block));
    cpu.push_back((timing::process_cpu_seconds() - c0) / static_cast<double>(per_block));
    nlohmann::json j = head("critic_block", b, o);
    j["updates"] = per_block;
    j["ms_per_update"] = 1e3 * wall.back();
    j["cpu_ms_per_update"] = 1e3 * cpu.back();
    std::printf("%s\n", j.dump().c_str());
  }
  nlohmann::json s = head("critic", b, o);
  s["batch"] = c.batch_size;
  s["independent_minibatches"] = c.independent_minibatches;
  s["critic_target"] = c.critic_target;
  s["optimizer"] = optimizer_plugin(b, "critic");
  s["updates"] = per_block * o.blocks;
  s["replay_size"] = std::as_const(*b.agent).replay().size();
  s["median_ms"] = 1e3 * median(wall);
  // Blocks of equal size: the mean of their per-update times is the phase's time per update.
  s["phase_mean_ms"] =
      1e3 * std::accumulate(wall.begin(), wall.end(), 0.0) / static_cast<double>(wall.size());
  // Columns of s' that went through the actor's MLP (the memoized next-action heads).
  s["actor_columns_per_update"] = static_cast<double>(b.agent->next_head_forwards() - columns0) /
                                  static_cast<double>(per_block * o.blocks);
  s["min_ms"] = 1e3 * *std::min_element(wall.begin(), wall.end());
  s["max_ms"] = 1e3 * *std::max_element(wall.begin(), wall.end());
  s["cpu_median_ms"] = 1e3 * median(cpu);
  s["critic_params"] = b.agent->critics().params().size();
  s["machine"] = machine();
  std::printf("%s\n", s.dump().c_str());
  return kSuccess;
}

int run_actor(const BenchNnOptions& o) {
  const auto S = static_cast<std::size_t>(o.states);
  Bench b = make_bench(o, std::max<std::size_t>(S, 10'000));
  const auto& c = b.agent->config();
  const auto& rb = std::as_const(*b.agent).replay();
  const std::size_t obs_dim = rb.obs_dim();
  // |D| states from the replay buffer, weighted as the reference weights an episode's states
  // (gamma^t, t counted within 1000-step episodes), none masked.
  nn::Matrix<float> obs(static_cast<nn::Index>(obs_dim), static_cast<nn::Index>(S));
  std::vector<float> weights(S), mask(S, 1.0f);
  for (std::size_t s = 0; s < S; ++s) {
    std::memcpy(obs.col(static_cast<nn::Index>(s)).data(), rb.obs(s), obs_dim * sizeof(float));
    weights[s] = static_cast<float>(
        agents::state_weight(static_cast<std::int64_t>(s % 1000), c.gamma, c.discounted_actor));
  }
  b.agent->set_actor_batch(obs, weights, mask);
  b.agent->actor_update();  // warm-up
  std::vector<double> wall, cpu;
  for (int k = 0; k < o.repeat; ++k) {
    const double c0 = timing::process_cpu_seconds();
    const auto t0 = Clock::now();
    b.agent->actor_update();
    wall.push_back(seconds_since(t0));
    cpu.push_back(timing::process_cpu_seconds() - c0);
    nlohmann::json j = head("actor_step", b, o);
    j["ms"] = 1e3 * wall.back();
    j["cpu_ms"] = 1e3 * cpu.back();
    std::printf("%s\n", j.dump().c_str());
  }
  nlohmann::json s = head("actor", b, o);
  s["states"] = S;
  s["samples_per_state"] = c.actor_samples;
  s["actor_hidden"] = c.actor_hidden;
  s["optimizer"] = optimizer_plugin(b, "actor");
  s["steps"] = o.repeat;
  s["median_ms"] = 1e3 * median(wall);
  s["min_ms"] = 1e3 * *std::min_element(wall.begin(), wall.end());
  s["cpu_median_ms"] = 1e3 * median(cpu);
  s["machine"] = machine();
  std::printf("%s\n", s.dump().c_str());
  return kSuccess;
}

void common_options(CLI::App* sub, BenchNnOptions& o) {
  sub->add_option("--task", o.task, "task id (ignored with --config)");
  sub->add_option("--config", o.config, "an ON-SAC config whose [env] and [agent] are used")
      ->check(CLI::ExistingFile);
  sub->add_option("--threads", o.threads, "threads of the network kernels (caller included)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--set", o.sets, "override a configuration value: key=value (repeatable)");
}

}  // namespace

void register_bench_nn(CLI::App& bench, Action& action) {
  auto critic = std::make_shared<BenchNnOptions>();
  CLI::App* c = bench.add_subcommand(
      "critic",
      "Time of one ON-SAC critic-ensemble training step (the real agent's) over a critic phase on "
      "a full replay buffer: the median over blocks and the phase mean");
  common_options(c, *critic);
  c->add_option("--updates", critic->updates,
                "critic updates timed in all, from the start of a phase (5000: the reference's)")
      ->check(CLI::PositiveNumber);
  c->add_option("--blocks", critic->blocks, "timed blocks; the median is over blocks")
      ->check(CLI::PositiveNumber);
  c->add_option("--transitions", critic->transitions,
                "replay transitions filled before timing (default: the buffer's capacity)")
      ->check(CLI::PositiveNumber);
  c->callback([critic, &action] { action = [critic] { return run_critic(*critic); }; });

  auto actor = std::make_shared<BenchNnOptions>();
  CLI::App* a = bench.add_subcommand(
      "actor", "Median time of one ON-SAC full-batch actor step (the real agent's)");
  common_options(a, *actor);
  a->add_option("--states", actor->states, "states in the actor's batch |D|")
      ->check(CLI::PositiveNumber);
  a->add_option("--repeat", actor->repeat, "timed actor steps")->check(CLI::PositiveNumber);
  a->callback([actor, &action] { action = [actor] { return run_actor(*actor); }; });
}

}  // namespace onsac::cli
