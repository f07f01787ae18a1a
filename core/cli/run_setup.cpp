#include "run_setup.hpp"

#include "algorithms.hpp"

#include <onsac/config/binding.hpp>
#include <onsac/config/diagnostics.hpp>
#include <onsac/config/suggest.hpp>
#include <onsac/env/resources.hpp>
#include <onsac/train/checkpoint.hpp>
#include <onsac/train/trainer_config.hpp>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <utility>
#include <variant>

namespace onsac::cli {
namespace fs = std::filesystem;

std::string toml_string(const std::string& s) {
  toml::table t;
  t.insert("v", s);
  std::ostringstream os;
  os << t;
  const std::string text = os.str();  // v = '...' or v = "..."
  return text.substr(text.find('=') + 2);
}

namespace {
// The observation layout switches of a task (Gymnasium v5's *_observation keys): they define the
// policy's input, so evaluation keeps the trained values.
template <class P>
void keep_observation_layout(P& fresh, const P& trained) {
  if constexpr (requires { fresh.exclude_current_positions_from_observation; })
    fresh.exclude_current_positions_from_observation =
        trained.exclude_current_positions_from_observation;
  if constexpr (requires { fresh.include_cinert_in_observation; })
    fresh.include_cinert_in_observation = trained.include_cinert_in_observation;
  if constexpr (requires { fresh.include_cvel_in_observation; })
    fresh.include_cvel_in_observation = trained.include_cvel_in_observation;
  if constexpr (requires { fresh.include_qfrc_actuator_in_observation; })
    fresh.include_qfrc_actuator_in_observation = trained.include_qfrc_actuator_in_observation;
  if constexpr (requires { fresh.include_cfrc_ext_in_observation; })
    fresh.include_cfrc_ext_in_observation = trained.include_cfrc_ext_in_observation;
  if constexpr (requires { fresh.contact_force_range; })  // clips cfrc_ext in the observation
    fresh.contact_force_range = trained.contact_force_range;
}
}  // namespace

env::EnvConfig evaluation_env(const env::EnvConfig& training, bool task_defaults) {
  env::EnvConfig e = training;
  // Evaluation measures the nominal task: a training perturbation (domain randomisation) is not
  // applied to it (`onsac robustness` evaluates under perturbations).
  e.perturbation = env::Perturbation{};
  if (!task_defaults) return e;
  e.task = env::default_task_params(env::task_id(training.task));
  std::visit(
      [&](auto& fresh) {
        using P = std::remove_cvref_t<decltype(fresh)>;
        const P& trained = std::get<P>(training.task);
        fresh.xml_file = trained.xml_file;
        fresh.frame_skip = trained.frame_skip;
        fresh.max_episode_steps = trained.max_episode_steps;
        keep_observation_layout(fresh, trained);
      },
      e.task);
  return e;
}

namespace {

toml::table task_table(const env::TaskParams& params, const fs::path& model, bool custom_model) {
  toml::table t;
  std::visit([&](const auto& p) { t = config::to_table(p); }, params);
  t.insert_or_assign("id", std::string(env::task_id(params)));
  if (custom_model) t.insert_or_assign("xml_file", fs::absolute(model).string());
  return t;
}

}  // namespace

std::unique_ptr<Job> prepare_job(const fs::path& config_file,
                                 const std::vector<std::string>& overrides,
                                 const fs::path& run_dir) {
  return prepare_job(config::Document::load(config_file), overrides, run_dir);
}

std::unique_ptr<Job> prepare_job(config::Document doc, const std::vector<std::string>& overrides,
                                 const fs::path& run_dir) {
  auto job = std::make_unique<Job>();
  job->doc = std::move(doc);
  job->doc.apply_overrides(env::expand_env_overrides(job->doc, overrides));
  job->config = config::read<JobConfig>(job->doc);
  JobConfig& c = job->config;

  // After the top level (read<JobConfig>), every section is checked and their problems are
  // reported together: [train], [env], the environment built from it, and the algorithm's
  // [agent] and [optimizer.*] (these only when the environment could be built).
  std::vector<config::Diagnostic> problems;
  const auto collect = [&](auto&& check) {
    try {
      check();
    } catch (const config::ConfigError& e) {
      problems.insert(problems.end(), e.diagnostics().begin(), e.diagnostics().end());
    }
  };
  const AlgorithmEntry* algo = find_algorithm(c.algorithm.value);
  if (!algo) {
    std::vector<std::string> names;
    for (const auto& a : algorithms()) names.emplace_back(a.name);
    const auto near = config::suggest(c.algorithm.value, names);
    problems.push_back(
        config::Diagnostic{c.algorithm.where, "algorithm",
                           "unknown algorithm '" + c.algorithm.value + "'" +
                               (near ? "; did you mean '" + *near + "'?" : std::string()),
                           "known algorithms: " + algorithm_names()});
  }
  collect([&] { job->schedule = config::bind<train::TrainSection>(c.train); });
  // Whether a check added problems (the later checks need what the earlier ones built).
  const auto passes = [&](auto&& check) {
    const std::size_t before = problems.size();
    collect(check);
    return problems.size() == before;
  };
  bool env_ok = passes([&] { job->env = env::read_env_config(job->doc); });
  job->algorithm = c.algorithm.value;
  job->seed = c.run.seed;
  job->run_dir = run_dir.empty() ? c.run.directory() : run_dir;

  const auto plugin_dirs = c.plugins.directories(job->doc.base_directory());
  // A directory (or plugin file) the config names must exist: a typo would otherwise fall back
  // silently to a plugin of the same name elsewhere on the search path.
  for (const auto& d : plugin_dirs) {
    if (std::filesystem::is_directory(d) || std::filesystem::is_regular_file(d)) continue;
    const config::RawTable root = job->doc.table();
    const toml::node* path = root.get("plugins") ? root.get("plugins")->as_table()->get("path")
                                                 : nullptr;  // (read<JobConfig> checked types)
    problems.push_back(config::Diagnostic{
        path ? config::location_of(path->source(), job->doc.name()) : root.location(),
        "plugins.path", "plugin directory or file " + d.string() + " does not exist",
        "relative entries are relative to the config file's folder; `onsac plugins --verbose` "
        "lists the search path"});
  }
  job->registry = std::make_unique<host::PluginRegistry>(host::search_path(plugin_dirs));

  // The environment is built once now so that every problem with it (plugin, model, engine
  // parameters, missing capabilities) is reported before the run starts; then the algorithm
  // (its [agent] and [optimizer.*], which need the environment's dimensions). Their problems are
  // reported with those of [train] and [env] above.
  if (env_ok) {
    env_ok = passes([&] {
      try {
        const auto train_env = env::make_env(job->env, *job->registry, job->seed);
        static const std::string kEvalEnv =
            "the evaluation env (the task with its default reward, the trained observation "
            "layout): ";
        // The evaluation env (the task's default reward) must show the policy the same
        // observation and take the same actions.
        std::unique_ptr<env::Env> eval_env;
        try {
          eval_env = env::make_env(evaluation_env(job->env, true), *job->registry, 0);
        } catch (const config::ConfigError& e) {
          // Say which env it was: a setting the user changed for training is back at its
          // default here.
          std::vector<config::Diagnostic> ds = e.diagnostics();
          for (auto& d : ds) d.message = kEvalEnv + d.message;
          throw config::ConfigError(std::move(ds));
        } catch (const host::PluginError& e) {
          throw host::PluginError(kEvalEnv + e.what());
        }
        if (eval_env->observation_size() != train_env->observation_size() ||
            eval_env->action_size() != train_env->action_size())
          throw config::ConfigError(config::Diagnostic{
              job->env.plugin_where, "env.task",
              "the evaluation env (the task with its default reward) has " +
                  std::to_string(eval_env->observation_size()) + " observations and " +
                  std::to_string(eval_env->action_size()) + " actions, the training env " +
                  std::to_string(train_env->observation_size()) + " and " +
                  std::to_string(train_env->action_size()),
              "an internal error of the evaluation set-up: please report it with this config"});
      } catch (const host::PluginError& e) {
        throw config::ConfigError(
            config::Diagnostic{job->env.plugin_where, "env.plugin", e.what(), {}});
      }
    });
  }
  if (env_ok) {
    job->task_id = std::string(env::task_id(job->env.task));
    const env::EnvConfig train_env = job->env;
    const host::PluginRegistry* registry = job->registry.get();
    const std::uint64_t seed = job->seed;
    // Each training env gets its own reset stream; the algorithm reseeds as it needs.
    auto env_count = std::make_shared<std::uint64_t>(0);
    job->context.make_env = [train_env, registry, seed, env_count] {
      return env::make_env(train_env, *registry,
                           Rng::derive(seed, "env.train." + std::to_string((*env_count)++)).next());
    };
    const env::EnvConfig eval_env = evaluation_env(job->env, true);
    job->make_eval_env = [eval_env, registry] { return env::make_env(eval_env, *registry, 0); };

    job->context.agent = c.agent;
    job->context.optimizers = c.optimizer;
    job->context.plugins = job->registry.get();
    job->context.seed = job->seed;
    job->context.total_steps = job->schedule.total_steps;
    if (algo) collect([&] { job->agent = algo->factory(job->context); });
  }
  if (!problems.empty()) throw config::ConfigError(std::move(problems));

  // The resolved config: every section with its defaults, paths made absolute.
  toml::table& r = job->resolved;
  r.insert_or_assign("algorithm", job->algorithm);
  r.insert_or_assign("run", config::to_table(c.run));
  toml::table plugins;
  toml::array paths;
  for (const auto& d : plugin_dirs) paths.push_back(fs::absolute(d).string());
  plugins.insert_or_assign("path", std::move(paths));
  r.insert_or_assign("plugins", std::move(plugins));
  toml::table envt;
  envt.insert_or_assign("plugin", job->env.plugin);
  bool custom_model = false;
  std::visit([&](const auto& p) { custom_model = p.xml_file.has_value(); }, job->env.task);
  envt.insert_or_assign("task", task_table(job->env.task, job->env.model, custom_model));
  {
    const auto& plugin = job->registry->find(ONSAC_PLUGIN_ENVIRONMENT, job->env.plugin);
    envt.insert_or_assign("engine", config::resolve_params(job->env.engine, plugin.params.data(),
                                                           plugin.params.size(), job->env.plugin)
                                        .table()
                                        .copy());
  }
  envt.insert_or_assign("perturbation", env::perturbation_table(job->env.perturbation));
  r.insert_or_assign("env", std::move(envt));
  r.insert_or_assign("train", config::to_table(job->schedule));
  for (auto&& [k, v] : job->context.resolved) r.insert_or_assign(k.str(), v);
  return job;
}

void write_resolved_config(const Job& job) {
  fs::create_directories(job.run_dir);
  std::string text =
      "# The resolved configuration of this run: every key, defaults included.\n"
      "# Repeat the run with: onsac train --config " +
      (job.run_dir / kResolvedConfigFile).string() + " --out <new dir>\n";
  text += config::format_toml(job.resolved);
  train::write_file_atomically(job.run_dir / kResolvedConfigFile, text);
}

std::vector<std::string> budget_warnings(const Job& job) {
  std::vector<std::string> out = job.context.warnings;  // the algorithm's own (its factory's)
  if (job.schedule.eval_interval > job.schedule.total_steps)
    out.push_back("train.eval_interval (" + std::to_string(job.schedule.eval_interval) +
                  ") > train.total_steps (" + std::to_string(job.schedule.total_steps) +
                  "): no evaluation will run");
  return out;
}

std::vector<std::string> plugin_warnings(const host::PluginRegistry& registry) {
  std::vector<std::string> out;
  for (const host::SearchDir& d : registry.searched())
    if (d.origin == "ONSAC_PLUGIN_PATH" && !d.path.empty() && !fs::exists(d.path))
      out.push_back("ONSAC_PLUGIN_PATH names " + d.path.string() + ", which does not exist");
  // A file the user pointed at that did not load: a plugin of the same name further down the
  // search path (e.g. the build tree's) would otherwise be used without a word.
  for (const host::Rejection& r : registry.rejected()) {
    if (r.shadowed || r.not_a_plugin || (r.origin != "config" && r.origin != "ONSAC_PLUGIN_PATH"))
      continue;
    out.push_back("plugin file " + r.file.string() + " (from " +
                  (r.origin == "config" ? std::string("[plugins] path") : r.origin) +
                  ") was not loaded: " + r.reason +
                  "; a plugin of the same name elsewhere on the search path is used instead, if "
                  "there is one");
  }
  return out;
}

std::string plugins_used(const Job& job) {
  std::vector<std::pair<std::uint32_t, std::string>> wanted = {
      {ONSAC_PLUGIN_ENVIRONMENT, job.env.plugin}};
  if (const toml::table* opt = job.resolved["optimizer"].as_table())
    for (auto&& [role, t] : *opt)
      if (const toml::table* tt = t.as_table())
        if (auto name = (*tt)["plugin"].value<std::string>())
          wanted.emplace_back(ONSAC_PLUGIN_OPTIMIZER, *name);
  std::string text;
  std::set<std::string> listed;
  for (const auto& [kind, name] : wanted) {
    const host::PluginDescriptor* p = job.registry->try_find(kind, name);
    if (!p || !listed.insert(p->file.string()).second) continue;
    text += (text.empty() ? "" : ", ") + p->name + " " + p->version + " (" + p->file.string() + ")";
  }
  return text;
}

void finish_run(const Job& job) {
  // summary.json from the last rows of metrics.csv.
  std::ifstream in(job.run_dir / "metrics.csv");
  std::string header, line, last, last_eval;
  std::getline(in, header);
  std::vector<std::string> cols;
  {
    std::stringstream ss(header);
    std::string c;
    while (std::getline(ss, c, ',')) cols.push_back(c);
  }
  auto split = [](const std::string& l) {
    std::vector<std::string> v;
    std::stringstream ss(l);
    std::string x;
    while (std::getline(ss, x, ',')) v.push_back(x);
    if (!l.empty() && l.back() == ',') v.emplace_back();
    return v;
  };
  nlohmann::json summary;
  summary["algorithm"] = job.algorithm;
  summary["task"] = job.task_id;
  summary["seed"] = job.seed;
  double best = -INFINITY;
  std::vector<std::string> final_row, final_eval;
  std::size_t eval_col = cols.size();
  for (std::size_t i = 0; i < cols.size(); ++i)
    if (cols[i] == "eval_return") eval_col = i;
  while (std::getline(in, line)) {
    auto v = split(line);
    final_row = v;
    if (eval_col < v.size() && !v[eval_col].empty()) {
      final_eval = v;
      best = std::max(best, std::stod(v[eval_col]));
    }
  }
  for (std::size_t i = 0; i < cols.size() && i < final_row.size(); ++i)
    if (cols[i] == "env_steps" || cols[i] == "wall_time" || cols[i] == "iteration")
      summary[cols[i]] = final_row[i].empty() ? 0.0 : std::stod(final_row[i]);
  if (!final_eval.empty()) {
    for (std::size_t i = 0; i < cols.size() && i < final_eval.size(); ++i)
      if (cols[i].rfind("eval_", 0) == 0 && !final_eval[i].empty())
        summary["final_" + cols[i]] = std::stod(final_eval[i]);
    summary["best_eval_return"] = best;
  }
  train::write_file_atomically(job.run_dir / "summary.json", summary.dump(2) + "\n");
  std::fprintf(stderr, "onsac train: summary: %s\n", summary.dump().c_str());

  if (!job.schedule.plot) return;
  fs::path script;
  try {
    script = env::find_data_file("scripts/plot_run.py");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "onsac train: no plot: %s\n", e.what());
    return;
  }
  // Debian's interpreter, where python3-matplotlib lives, even when another python3 is first on
  // PATH.
  const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  const std::string cmd = python + " '" + script.string() + "' '" + job.run_dir.string() + "' 1>&2";
  if (std::system(cmd.c_str()) != 0)
    std::fprintf(stderr,
                 "onsac train: the learning-curve plot failed (is python3-matplotlib installed?); "
                 "the run itself is complete\n");
}

}  // namespace onsac::cli
