// make_ppo(): [agent] -> PpoConfig, [optimizer.agent] -> the optimizer plugin, num_envs training
// environments, and the resolved tables for the run's config.toml.
#include <onsac/agents/common/optimizer_keys.hpp>
#include <onsac/agents/ppo/agent.hpp>
#include <onsac/agents/ppo/ppo.hpp>
#include <onsac/config/diagnostics.hpp>
#include <onsac/train/plugins.hpp>

#include <stdexcept>
#include <string>

namespace onsac::agents {
namespace {

// CleanRL: torch.optim.Adam(agent.parameters(), lr=3e-4, eps=1e-5) (betas 0.9, 0.999).
config::PluginSection default_section() {
  toml::table t;
  t.insert("learning_rate", 3e-4);
  t.insert("eps", 1e-5);
  return config::PluginSection{"adam", config::RawTable(std::move(t), "optimizer.agent")};
}

}  // namespace

std::unique_ptr<train::Algorithm> make_ppo(train::AlgorithmContext& ctx) {
  if (ctx.plugins == nullptr)
    throw std::logic_error("make_ppo: the context has no plugin registry");
  reject_optimizer_keys(ctx.agent, "[optimizer.agent] (PPO has one optimizer)", "agent");
  const PpoConfig cfg = config::bind<PpoConfig>(ctx.agent);
  const auto batch =
      static_cast<std::uint64_t>(cfg.num_steps) * static_cast<std::uint64_t>(cfg.num_envs);
  if (batch > ctx.total_steps)
    ctx.warnings.push_back("agent.num_steps x agent.num_envs (" + std::to_string(batch) +
                           ") > train.total_steps (" + std::to_string(ctx.total_steps) +
                           "): not one rollout completes, so PPO never updates");
  for (const auto& [role, section] : ctx.optimizers)
    if (role != "agent")
      throw config::ConfigError(
          config::Diagnostic{section.params.location(), "optimizer." + role,
                             "PPO has no optimizer role '" + role + "'",
                             "PPO has one optimizer over all its parameters: [optimizer.agent]"});
  const auto it = ctx.optimizers.find("agent");
  const config::PluginSection section = it != ctx.optimizers.end() ? it->second : default_section();

  std::vector<std::unique_ptr<env::Env>> envs;
  for (int e = 0; e < cfg.num_envs; ++e) envs.push_back(ctx.make_env());
  const std::size_t O = envs.front()->observation_size(), A = envs.front()->action_size();

  toml::table resolved_opt;
  auto opt =
      train::make_optimizer(*ctx.plugins, section, PpoAgent::param_count(cfg, O, A), &resolved_opt);
  ctx.resolved.insert_or_assign("agent", config::to_table(cfg));
  toml::table optimizers;
  optimizers.insert_or_assign("agent", std::move(resolved_opt));
  ctx.resolved.insert_or_assign("optimizer", std::move(optimizers));
  return std::make_unique<PpoAgent>(cfg, std::move(envs), std::move(opt), ctx.seed,
                                    ctx.total_steps);
}

}  // namespace onsac::agents
