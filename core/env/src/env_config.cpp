#include <onsac/config/binding.hpp>
#include <onsac/config/checks.hpp>
#include <onsac/env/env_config.hpp>
#include <onsac/env/resources.hpp>

#include <algorithm>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <variant>

namespace onsac::env {
namespace {

using config::Diagnostic;
using config::Located;
using config::RawTable;

struct Root {
  RawTable env;
  RawTable others;
  template <class V>
  void visit(V& v) {
    v("env", env, "the environment: plugin, task, engine parameters");
    v.rest(others);
  }
};

template <class TaskMember>
struct EnvTable {
  Located<std::string> plugin{"mujoco", {}, {}};
  TaskMember task;
  RawTable engine;
  RawTable perturbation;
  template <class V>
  void visit(V& v) {
    v("plugin", plugin, "environment plugin (`onsac plugins` lists them)");
    v("task", task, "task id (e.g. \"Hopper-v5\"), or a table with `id` and parameters",
      config::required());
    v("engine", engine, "the plugin's own parameters");
    v("perturbation", perturbation,
      "mass/friction/actuator scales, obs_noise, action_delay (none by default)");
  }
};

struct TaskHead {
  Located<std::string> id;
  RawTable rest;
  template <class V>
  void visit(V& v) {
    v("id", id, "task id, e.g. \"Hopper-v5\"", config::required());
    v.rest(rest);
  }
};

// A task's parameters plus the `id` key of the long form, bound on the same table.
template <class P>
struct WithId {
  std::string id;
  P* params;
  template <class V>
  void visit(V& v) {
    v("id", id, "task id", config::required());
    params->visit(v);
  }
};

TaskParams task_params(const Located<std::string>& id) {
  try {
    return default_task_params(id.value);
  } catch (const std::invalid_argument& e) {
    throw config::ConfigError(Diagnostic{id.where, id.key, e.what(), {}});
  }
}

}  // namespace

std::vector<std::string> expand_env_overrides(const config::Document& doc,
                                              std::span<const std::string> overrides) {
  std::vector<std::string> out(overrides.begin(), overrides.end());
  const auto* task = doc.root().at_path("env.task").as_string();
  if (!task) return out;
  const bool sets_parameter = std::any_of(overrides.begin(), overrides.end(), [](const auto& o) {
    return o.rfind("env.task.", 0) == 0;
  });
  if (sets_parameter) {
    toml::table t;
    t.insert("id", task->get());
    std::string inline_table = "env.task=";
    inline_table.append(config::format_value(t));
    out.insert(out.begin(), inline_table);
  }
  return out;
}

EnvConfig read_env_config(const config::Document& doc) {
  const Root root = config::bind<Root>(doc.table());
  if (root.env.empty() && !root.env.contains("task")) {
    throw config::ConfigError(Diagnostic{root.env.location(), "env",
                                         "the configuration has no [env] table",
                                         "add [env] with task = \"Hopper-v5\" (see configs/env/)"});
  }
  EnvConfig out;
  const toml::node* task_node = root.env.get("task");
  config::SourceLocation task_where = root.env.location();
  config::SourceLocation xml_where = root.env.location();
  if (task_node && task_node->is_table()) {
    const auto env = config::bind<EnvTable<RawTable>>(root.env);
    out.plugin = env.plugin.value;
    out.plugin_where = env.plugin.where;
    out.engine = env.engine;
    out.perturbation = read_perturbation(env.perturbation);
    const auto head = config::bind<TaskHead>(env.task);
    out.task = task_params(head.id);
    task_where = env.task.location();
    xml_where = env.task.location_of("xml_file");
    std::visit(
        [&](auto& p) {
          WithId<std::remove_cvref_t<decltype(p)>> t{{}, &p};
          config::bind(env.task, t);
        },
        out.task);
  } else {
    const auto env = config::bind<EnvTable<Located<std::string>>>(root.env);
    out.plugin = env.plugin.value;
    out.plugin_where = env.plugin.where;
    out.engine = env.engine;
    out.perturbation = read_perturbation(env.perturbation);
    out.task = task_params(env.task);
    task_where = env.task.where;
  }
  try {
    (void)make_task(out.task);  // validates the values
  } catch (const std::invalid_argument& e) {
    throw config::ConfigError(Diagnostic{task_where, "env.task", e.what(), {}});
  }
  try {
    out.model = model_path(out.task, doc.base_directory());
  } catch (const std::runtime_error& e) {
    throw config::ConfigError(Diagnostic{task_where, "env.task", e.what(), {}});
  }
  // A model file of the user's: checked here, so that the error points at the key (the plugin
  // would report it as a failure to create its object).
  const bool own_model = std::visit([](const auto& p) { return p.xml_file.has_value(); }, out.task);
  if (own_model) {
    std::error_code ec;
    const auto status = std::filesystem::status(out.model, ec);
    if (!std::filesystem::is_regular_file(status))
      throw config::ConfigError(Diagnostic{
          xml_where, "env.task.xml_file",
          "the model file " + out.model.string() +
              (std::filesystem::exists(status) ? " is not a regular file" : " does not exist"),
          "a relative xml_file is relative to the config file's folder; leave it out for the "
          "project's own model"});
  }
  return out;
}

std::unique_ptr<Env> make_env(const EnvConfig& cfg, const host::PluginRegistry& registry,
                              std::uint64_t seed) {
  const host::PluginDescriptor& plugin = registry.find(ONSAC_PLUGIN_ENVIRONMENT, cfg.plugin);
  const config::ResolvedParams params =
      config::resolve_params(cfg.engine, plugin.params.data(), plugin.params.size(), cfg.plugin);
  const std::string model = cfg.model.string();
  onsac_create_request request{};
  request.params = params.data();
  request.param_count = params.size();
  request.path = model.c_str();
  std::shared_ptr<Physics> physics = host::create<Physics>(plugin, request);
  auto env = std::make_unique<Env>(std::move(physics), make_task(cfg.task), seed);
  if (cfg.perturbation.active()) env->set_perturbation(cfg.perturbation);
  return env;
}

}  // namespace onsac::env
