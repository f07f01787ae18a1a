// A guard for the usual mistake of writing an optimizer's hyperparameter (learning_rate, b1, ...)
// under [agent]: the generic "unknown key" message would list the agent's keys, while the fix is
// another table, [optimizer.<role>].
#pragma once

#include <onsac/config/document.hpp>

#include <string_view>

namespace onsac::agents {

// Throws config::ConfigError naming every such key of `agent` (at its position) and, in the hint,
// the algorithm's optimizer tables (`roles`, e.g. "[optimizer.actor], [optimizer.critic]").
void reject_optimizer_keys(const config::RawTable& agent, std::string_view roles,
                           std::string_view example_role);

}  // namespace onsac::agents
