// make_onsac(): [agent] -> OnsacConfig, [optimizer.<role>] -> optimizer plugins, the training
// environment, and the resolved tables for the run's config.toml.
#include <onsac/agents/common/optimizer_keys.hpp>
#include <onsac/agents/onsac/agent.hpp>
#include <onsac/agents/onsac/onsac.hpp>
#include <onsac/config/diagnostics.hpp>
#include <onsac/train/plugins.hpp>

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace onsac::agents {
namespace {

// The reference's optimizers (spec §2): RMSProp with optax semantics for the actor (and the
// temperature), Adam for the critics, all at 3e-4.
config::PluginSection default_section(const std::string& role) {
  toml::table t;
  std::string plugin;
  if (role == "critic") {
    plugin = "adam";
    t.insert("learning_rate", 3e-4);
  } else {
    plugin = "rmsprop";
    t.insert("learning_rate", 3e-4);
    t.insert("decay", 0.9);
    t.insert("eps", 1e-8);
    t.insert("eps_in_sqrt", true);
  }
  return config::PluginSection{plugin, config::RawTable(std::move(t), "optimizer." + role)};
}

}  // namespace

std::unique_ptr<train::Algorithm> make_onsac(train::AlgorithmContext& ctx) {
  if (ctx.plugins == nullptr)
    throw std::logic_error("make_onsac: the context has no plugin registry");
  reject_optimizer_keys(
      ctx.agent, "[optimizer.actor], [optimizer.critic] and [optimizer.temperature]", "critic");
  const OnsacConfig cfg = config::bind<OnsacConfig>(ctx.agent);
  if (cfg.update_after > 0 && cfg.update_after >= ctx.total_steps)
    ctx.warnings.push_back("agent.update_after (" + std::to_string(cfg.update_after) +
                           ") >= train.total_steps (" + std::to_string(ctx.total_steps) +
                           "): no gradient step will run and the policy stays random; lower "
                           "agent.update_after and agent.warmup_steps or raise train.total_steps");

  for (const auto& [role, section] : ctx.optimizers) {
    if (role != "actor" && role != "critic" && role != "temperature")
      throw config::ConfigError(config::Diagnostic{
          section.params.location(), "optimizer." + role,
          "ON-SAC has no optimizer role '" + role + "'",
          "its roles are [optimizer.actor], [optimizer.critic] and [optimizer.temperature]"});
  }
  auto section = [&](const std::string& role) {
    const auto it = ctx.optimizers.find(role);
    return it != ctx.optimizers.end() ? it->second : default_section(role);
  };
  const config::PluginSection actor_section = section("actor");
  const config::PluginSection critic_section = section("critic");
  // The temperature takes the actor's settings unless it has its own section [ref].
  const auto t_it = ctx.optimizers.find("temperature");
  const config::PluginSection temp_section =
      t_it != ctx.optimizers.end() ? t_it->second : actor_section;

  std::unique_ptr<env::Env> env = ctx.make_env();
  const std::size_t O = env->observation_size(), A = env->action_size();

  OnsacAgent::Optimizers opt;
  toml::table r_actor, r_critic, r_temp;
  opt.actor = train::make_optimizer(*ctx.plugins, actor_section,
                                    OnsacAgent::actor_param_count(cfg, O, A), &r_actor);
  // An elementwise critic optimizer is made of pieces that the agent steps on its threads (the
  // same bits and the same checkpoint as one optimizer over all critic parameters).
  if (train::find_plugin(*ctx.plugins, ONSAC_PLUGIN_OPTIMIZER, critic_section)
          .has_capability("elementwise")) {
    std::vector<std::shared_ptr<Optimizer>> pieces;
    for (const std::size_t n : OnsacAgent::critic_pieces(cfg, O, A))
      pieces.push_back(train::make_optimizer(*ctx.plugins, critic_section, n, &r_critic));
    opt.critic = std::make_shared<PiecewiseOptimizer>(std::move(pieces));
  } else {
    opt.critic = train::make_optimizer(*ctx.plugins, critic_section,
                                       OnsacAgent::critic_param_count(cfg, O, A), &r_critic);
  }
  opt.temperature = train::make_optimizer(*ctx.plugins, temp_section, 1, &r_temp);

  ctx.resolved.insert_or_assign("agent", config::to_table(cfg));
  toml::table optimizers;
  optimizers.insert_or_assign("actor", std::move(r_actor));
  optimizers.insert_or_assign("critic", std::move(r_critic));
  optimizers.insert_or_assign("temperature", std::move(r_temp));
  ctx.resolved.insert_or_assign("optimizer", std::move(optimizers));

  try {
    return std::make_unique<OnsacAgent>(cfg, std::move(env), std::move(opt), ctx.seed);
  } catch (const std::invalid_argument& e) {
    // An environment the configuration cannot handle (e.g. unbounded actions to rescale).
    throw config::ConfigError(
        config::Diagnostic{ctx.agent.location_of("rescale_actions"), "agent", e.what(), {}});
  }
}

}  // namespace onsac::agents
