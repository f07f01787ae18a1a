// Config + plugin host: build plugin objects from config sections, with every problem reported as
// a configuration error at the line that caused it (unknown plugin at `plugin = ...`, unknown or
// out-of-range parameter at its key).
#pragma once

#include <onsac/config/plugin_params.hpp>
#include <onsac/optimizer.hpp>
#include <onsac/plugin_host/registry.hpp>

#include <toml++/toml.h>

#include <cstddef>
#include <memory>

namespace onsac::train {

// Finds the plugin of `kind` named by section.plugin; throws config::ConfigError located at the
// `plugin` key (with the host's explanation: what was found, a near-miss, where it searched).
const host::PluginDescriptor& find_plugin(const host::PluginRegistry& registry, uint32_t kind,
                                          const config::PluginSection& section);

// An optimizer for `n` parameters from [optimizer.<role>]. `resolved`, when given, receives the
// section with every parameter resolved (defaults included), for the run's config.toml.
std::shared_ptr<Optimizer> make_optimizer(const host::PluginRegistry& registry,
                                          const config::PluginSection& section, std::size_t n,
                                          toml::table* resolved = nullptr);

}  // namespace onsac::train
