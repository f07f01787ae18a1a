// reject_optimizer_keys: an optimizer's hyperparameter under [agent] is reported at its key with
// the table it belongs in; the agents' own keys pass.
#include <onsac/agents/common/optimizer_keys.hpp>

#include <onsac/config/binding.hpp>
#include <onsac/config/diagnostics.hpp>
#include <onsac/config/document.hpp>

#include <gtest/gtest.h>

#include <string>

namespace onsac::agents {
namespace {

struct Root {
  config::RawTable agent;
  template <class V>
  void visit(V& v) {
    v("agent", agent, "");
  }
};

TEST(OptimizerKeys, AreReportedAtTheirKeyWithTheTableTheyBelongIn) {
  const auto doc =
      config::Document::parse("[agent]\ngamma = 0.99\nlr = 3e-4\nb1 = 0.9\n", "a.toml");
  const Root r = config::read<Root>(doc);
  try {
    reject_optimizer_keys(r.agent, "[optimizer.actor] and [optimizer.critic]", "critic");
    ADD_FAILURE() << "expected a ConfigError";
  } catch (const config::ConfigError& e) {
    ASSERT_EQ(e.diagnostics().size(), 2u);
    const auto& lr = e.diagnostics()[1].key == "agent.lr" ? e.diagnostics()[1] : e.diagnostics()[0];
    EXPECT_EQ(lr.key, "agent.lr");
    EXPECT_EQ(lr.where.line, 3u);
    EXPECT_NE(lr.hint.find("--set optimizer.critic.learning_rate=..."), std::string::npos)
        << lr.hint;
    EXPECT_NE(lr.hint.find("[optimizer.actor] and [optimizer.critic]"), std::string::npos);
  }
  // The agent's own keys pass.
  const auto ok =
      config::Document::parse("[agent]\ngamma = 0.99\nlayer_norm_eps = 1e-6\n", "b.toml");
  EXPECT_NO_THROW(reject_optimizer_keys(config::read<Root>(ok).agent, "x", "critic"));
}

}  // namespace
}  // namespace onsac::agents
