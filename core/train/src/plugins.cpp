#include <onsac/train/plugins.hpp>

#include <onsac/config/diagnostics.hpp>

#include <string>

namespace onsac::train {

const host::PluginDescriptor& find_plugin(const host::PluginRegistry& registry, uint32_t kind,
                                          const config::PluginSection& section) {
  try {
    return registry.find(kind, section.plugin);
  } catch (const host::PluginError& e) {
    std::string msg = e.what();
    // The first line is the problem; the rest (found/searched/rejected) is the hint.
    const auto nl = msg.find('\n');
    config::Diagnostic d{section.plugin_location(), section.plugin_key(), msg.substr(0, nl),
                         nl == std::string::npos ? std::string() : msg.substr(nl + 3)};
    throw config::ConfigError(std::move(d));
  }
}

std::shared_ptr<Optimizer> make_optimizer(const host::PluginRegistry& registry,
                                          const config::PluginSection& section, std::size_t n,
                                          toml::table* resolved) {
  const host::PluginDescriptor& plugin = find_plugin(registry, ONSAC_PLUGIN_OPTIMIZER, section);
  const config::ResolvedParams params =
      config::resolve_params(section, plugin.params.data(), plugin.params.size());
  onsac_create_request request{params.data(), params.size(), static_cast<uint64_t>(n), nullptr};
  // A plugin that cannot make the object, or makes a wrong one, is reported at the config key
  // that chose it (as an environment plugin's failure is), before anything runs.
  const auto refuse = [&](const std::string& what) {
    throw config::ConfigError(config::Diagnostic{
        section.plugin_location(), section.plugin_key(), what,
        "check the plugin's settings in this table (`onsac plugins --verbose` lists them) or "
        "choose another plugin"});
  };
  std::shared_ptr<Optimizer> opt;
  try {
    opt = host::create<Optimizer>(plugin, request);
  } catch (const host::PluginError& e) {
    refuse(e.what());
  }
  if (opt->size() != n)
    refuse(plugin.file.string() + ": optimizer '" + plugin.name + "' was asked for " +
           std::to_string(n) + " parameters and reports " + std::to_string(opt->size()) +
           " (a faulty plugin)");
  if (resolved) {
    *resolved = params.table().copy();
    resolved->insert_or_assign("plugin", section.plugin);
  }
  return opt;
}

}  // namespace onsac::train
