#include <onsac/agents/common/optimizer_keys.hpp>

#include <onsac/config/diagnostics.hpp>

#include <string>
#include <vector>

namespace onsac::agents {

void reject_optimizer_keys(const config::RawTable& agent, std::string_view roles,
                           std::string_view example_role) {
  // Parameter names of the project's optimizer plugins (and common spellings of them, with the
  // name to use); none of them is a key of any algorithm's [agent].
  struct Name {
    std::string_view written, meant;
  };
  static constexpr Name kNames[] = {{"learning_rate", "learning_rate"},
                                    {"lr", "learning_rate"},
                                    {"b1", "b1"},
                                    {"b2", "b2"},
                                    {"beta1", "b1"},
                                    {"beta2", "b2"},
                                    {"eps", "eps"},
                                    {"eps_root", "eps_root"},
                                    {"momentum", "momentum"},
                                    {"nesterov", "nesterov"},
                                    {"dampening", "dampening"},
                                    {"decay", "decay"},
                                    {"centered", "centered"},
                                    {"weight_decay", "weight_decay"},
                                    {"optimizer", "plugin"}};
  std::vector<config::Diagnostic> found;
  for (const std::string& key : agent.keys()) {
    for (const Name& n : kNames) {
      if (key != n.written) continue;
      const std::string role(example_role), meant(n.meant);
      found.push_back(config::Diagnostic{
          agent.key_location(key), config::join_key(agent.path(), key),
          "'" + key + "' is an optimizer setting, not an [agent] key",
          "optimizers have their own tables, " + std::string(roles) + ": e.g. [optimizer." + role +
              "] " + meant + " = ..., or --set optimizer." + role + "." + meant + "=..."});
    }
  }
  if (!found.empty()) throw config::ConfigError(std::move(found));
}

}  // namespace onsac::agents
