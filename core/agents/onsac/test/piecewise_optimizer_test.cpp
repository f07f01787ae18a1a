// PiecewiseOptimizer against one optimizer of the same plugin over the whole vector: the built-in
// plugins' own step is the independent computation. Same parameters and state bit for bit, the
// same state blob byte for byte (so checkpoints keep their layout), blobs load both ways; and the
// agent's use of it: the critic gradient norm against a double-precision sum, the same training
// bits as an agent given one whole-vector optimizer.
#include "test_support.hpp"

#include <onsac/agents/common/piecewise_optimizer.hpp>
#include <onsac/common/random.hpp>
#include <onsac/train/plugins.hpp>

#include <cmath>
#include <cstring>
#include <numeric>

namespace onsac::agents::test {
namespace {

config::PluginSection section(const std::string& body) {
  const config::Document doc = config::Document::parse("[optimizer.x]\n" + body, "test.toml");
  Sections s = config::read<Sections>(doc);
  return s.optimizer.at("x");
}

std::shared_ptr<PiecewiseOptimizer> piecewise(const config::PluginSection& s,
                                              const std::vector<std::size_t>& sizes) {
  std::vector<std::shared_ptr<Optimizer>> pieces;
  for (const std::size_t n : sizes) pieces.push_back(train::make_optimizer(registry(), s, n));
  return std::make_shared<PiecewiseOptimizer>(std::move(pieces));
}

std::vector<std::byte> blob(const Optimizer& o) {
  std::vector<std::byte> b(o.state_bytes());
  o.save_state(b.data());
  return b;
}

bool same_floats(const std::vector<float>& x, const std::vector<float>& y) {
  return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * sizeof(float)) == 0;
}

std::vector<float> random_vector(Rng& rng, std::size_t n, double scale) {
  std::vector<float> v(n);
  for (auto& x : v) x = static_cast<float>(scale * rng.normal());
  return v;
}

TEST(SplitSizes, EqualAlignedPiecesAndTheRest) {
  for (const std::size_t n : {1u, 15u, 16u, 17u, 127u, 128u, 129u, 1000u, 354565u}) {
    for (const std::size_t p : {1u, 2u, 8u, 13u}) {
      const auto s = split_sizes(n, p);
      ASSERT_FALSE(s.empty());
      EXPECT_LE(s.size(), p) << n << " " << p;
      EXPECT_EQ(std::accumulate(s.begin(), s.end(), std::size_t{0}), n);
      for (std::size_t i = 0; i < s.size(); ++i) {
        EXPECT_GT(s[i], 0u);
        if (i + 1 < s.size()) {
          EXPECT_EQ(s[i] % 16, 0u);
          EXPECT_EQ(s[i], s[0]);
          EXPECT_LE(s.back(), s[0]);
        }
      }
    }
  }
  EXPECT_EQ(split_sizes(354565, 8).size(), 8u);
  // The Hopper critics (5 x 70913 parameters) in 8 pieces: ceil(354565 / 8) = 44321, rounded up to
  // a multiple of 16 floats (whole cache lines) = 2771 x 16 = 44336.
  EXPECT_EQ(split_sizes(354565, 8)[0], ((354565u + 7) / 8 + 15) / 16 * 16);
  EXPECT_THROW(split_sizes(10, 0), std::invalid_argument);
}

// Every option that changes the per-element arithmetic or the state of the three plugins.
class PiecewiseTest : public ::testing::TestWithParam<std::string> {};

TEST_P(PiecewiseTest, SameBitsAndTheSameBlobAsOneOptimizer) {
  const config::PluginSection s = section(GetParam());
  const std::size_t n = 1003;
  for (const auto& sizes :
       {split_sizes(n, 8), std::vector<std::size_t>{16, 48, 3, 936}, std::vector<std::size_t>{n}}) {
    auto whole = train::make_optimizer(registry(), s, n);
    auto pw = piecewise(s, sizes);
    ASSERT_EQ(pw->size(), n);
    ASSERT_EQ(pw->pieces(), sizes.size());
    EXPECT_EQ(pw->state_bytes(), whole->state_bytes());
    Rng rng(7);
    std::vector<float> p1 = random_vector(rng, n, 1.0), p2 = p1;
    for (int t = 0; t < 5; ++t) {
      const std::vector<float> g = random_vector(rng, n, t == 3 ? 0.0 : 0.1);
      if (t == 2) {
        whole->set_learning_rate(0.5 * whole->learning_rate());
        pw->set_learning_rate(0.5 * pw->learning_rate());
      }
      whole->step(p1.data(), g.data());
      if (t % 2 == 0) {
        pw->step(p2.data(), g.data());
      } else {
        for (std::size_t i = pw->pieces(); i-- > 0;) pw->step_piece(i, p2.data(), g.data());
      }
      ASSERT_TRUE(same_floats(p1, p2)) << "step " << t;
      EXPECT_EQ(blob(*pw), blob(*whole)) << "step " << t;
    }
    EXPECT_EQ(pw->step_count(), whole->step_count());
    EXPECT_EQ(pw->learning_rate(), whole->learning_rate());

    // Blobs load both ways and the runs continue in step.
    auto whole2 = train::make_optimizer(registry(), s, n);
    auto pw2 = piecewise(s, sizes);
    const auto b = blob(*whole);
    ASSERT_TRUE(pw2->load_state(b.data(), b.size()));
    ASSERT_TRUE(whole2->load_state(b.data(), b.size()));
    const auto pb = blob(*pw);
    auto whole3 = train::make_optimizer(registry(), s, n);
    ASSERT_TRUE(whole3->load_state(pb.data(), pb.size()));
    pw2->set_learning_rate(pw->learning_rate());
    whole3->set_learning_rate(pw->learning_rate());
    std::vector<float> p3 = p1, p4 = p1;
    const std::vector<float> g = random_vector(rng, n, 0.1);
    pw->step(p2.data(), g.data());
    pw2->step(p3.data(), g.data());
    whole3->step(p4.data(), g.data());
    EXPECT_TRUE(same_floats(p2, p3));
    EXPECT_TRUE(same_floats(p2, p4));

    pw->reset();
    whole->reset();
    EXPECT_EQ(pw->step_count(), 0u);
    EXPECT_EQ(blob(*pw), blob(*whole));
  }
}

INSTANTIATE_TEST_SUITE_P(
    Plugins, PiecewiseTest,
    ::testing::Values(
        "plugin = \"adam\"\n", "plugin = \"adam\"\nweight_decay = 0.01\neps_root = 1e-9\n",
        "plugin = \"adam\"\nbias_correction = false\n", "plugin = \"rmsprop\"\n",
        "plugin = \"rmsprop\"\neps_in_sqrt = false\ncentered = true\nmomentum = 0.9\n",
        "plugin = \"rmsprop\"\nmomentum = 0.9\nnesterov = true\ninitial_scale = 1.0\n",
        "plugin = \"sgd\"\n", "plugin = \"sgd\"\nmomentum = 0.9\ndampening = 0.1\n",
        "plugin = \"sgd\"\nmomentum = 0.9\nnesterov = true\n"),
    [](const auto& i) { return "option_set" + std::to_string(i.index); });

TEST(Piecewise, RejectsForeignBlobsAndChangesNothing) {
  const config::PluginSection s = section("plugin = \"adam\"\n");
  auto pw = piecewise(s, split_sizes(500, 4));
  std::vector<float> p(500, 1.0f), g(500, 0.5f);
  pw->step(p.data(), g.data());
  const auto before = blob(*pw);
  auto other_size = train::make_optimizer(registry(), s, 499);
  auto rms = train::make_optimizer(registry(), section("plugin = \"rmsprop\"\n"), 500);
  for (const Optimizer* o : {static_cast<const Optimizer*>(other_size.get()),
                             static_cast<const Optimizer*>(rms.get())}) {
    const auto b = blob(*o);
    EXPECT_FALSE(pw->load_state(b.data(), b.size()));
    EXPECT_EQ(blob(*pw), before);
  }
  std::vector<std::byte> garbage(before.size(), std::byte{7});
  EXPECT_FALSE(pw->load_state(garbage.data(), garbage.size()));
  EXPECT_FALSE(pw->load_state(before.data(), before.size() - 4));
  EXPECT_EQ(blob(*pw), before);
  // A blob that passes the layout checks but that the pieces reject (another plugin's name).
  auto corrupt = before;
  corrupt[8] = std::byte{'x'};  // the plugin name
  EXPECT_FALSE(pw->load_state(corrupt.data(), corrupt.size()));
  EXPECT_EQ(blob(*pw), before);
  using Pieces = std::vector<std::shared_ptr<Optimizer>>;
  EXPECT_THROW(std::make_shared<PiecewiseOptimizer>(Pieces{}), std::invalid_argument);
  EXPECT_THROW(std::make_shared<PiecewiseOptimizer>(Pieces{nullptr}), std::invalid_argument);
}

// ---- in the agent ----

TEST(Piecewise, TheFactoryGivesTheCriticsAPiecewiseElementwiseOptimizer) {
  auto a = make_agent(small_config(), "Hopper-v5", 3);
  const auto* pw = dynamic_cast<const PiecewiseOptimizer*>(a->optimizers().critic.get());
  ASSERT_NE(pw, nullptr);
  const auto sizes = OnsacAgent::critic_pieces(a->config(), 11, 3);
  ASSERT_EQ(pw->pieces(), sizes.size());
  EXPECT_GT(pw->pieces(), 1u);
  for (std::size_t i = 0; i < sizes.size(); ++i) EXPECT_EQ(pw->piece_size(i), sizes[i]);
  EXPECT_EQ(pw->size(), a->critics().params().size());
}

TEST(Piecewise, CriticGradNormIsTheNormOfTheGradient) {
  for (const char* threads : {"threads = 1\n", "threads = 2\n"}) {
    auto a = make_agent(small_config(threads), "Hopper-v5", 3);
    std::vector<double> m(a->metric_names().size());
    a->iterate(m);  // fills the replay buffer (warm-up) and learns
    a->critic_update();
    double s = 0;
    for (const float g : a->critics().grads()) s += static_cast<double>(g) * g;
    EXPECT_GT(s, 0.0);
    EXPECT_NEAR(a->last_critic_step().grad_norm, std::sqrt(s), 1e-12 * std::sqrt(s)) << threads;
  }
}

// The agent with the factory's piecewise critic optimizer (stepped on 2 threads) against the same
// agent given ONE adam optimizer over all critic parameters: the same training, bit for bit.
TEST(Piecewise, AgentTrainsAsWithOneWholeOptimizer) {
  const std::string toml = small_config("threads = 2\n");
  auto a = make_agent(toml, "Hopper-v5", 5);

  train::AlgorithmContext ctx = context(toml, "Hopper-v5", 5);
  const OnsacConfig cfg = config::bind<OnsacConfig>(ctx.agent);
  OnsacAgent::Optimizers opt;
  const config::PluginSection rms = section(
      "plugin = \"rmsprop\"\nlearning_rate = 3e-4\ndecay = 0.9\neps = 1e-8\n"
      "eps_in_sqrt = true\n");
  opt.actor = train::make_optimizer(registry(), rms, OnsacAgent::actor_param_count(cfg, 11, 3));
  opt.temperature = train::make_optimizer(registry(), rms, 1);
  opt.critic =
      train::make_optimizer(registry(), section("plugin = \"adam\"\nlearning_rate = 3e-4\n"),
                            OnsacAgent::critic_param_count(cfg, 11, 3));
  OnsacAgent b(cfg, make_env("Hopper-v5"), opt, 5);

  const auto names = a->metric_names();
  std::vector<double> ma(names.size()), mb(ma.size());
  for (int i = 0; i < 3; ++i) {
    a->iterate(ma);
    b.iterate(mb);
    for (std::size_t j = 0; j < names.size(); ++j)
      if (!names[j].starts_with("time_") && names[j] != "updates_per_s") {
        EXPECT_EQ(std::memcmp(&ma[j], &mb[j], sizeof(double)), 0)
            << names[j] << ", iteration " << i << ": " << ma[j] << " vs " << mb[j];
      }
  }
  const auto pa = a->critics().params(), pb = b.critics().params();
  ASSERT_EQ(pa.size(), pb.size());
  EXPECT_EQ(std::memcmp(pa.data(), pb.data(), pa.size_bytes()), 0);
  EXPECT_EQ(a->last_critic_step().grad_norm, b.last_critic_step().grad_norm);
  train::Checkpoint ca, cb;
  a->save(ca);
  b.save(cb);
  const auto x = ca.get("onsac/optimizer/critic"), y = cb.get("onsac/optimizer/critic");
  ASSERT_EQ(x.size(), y.size());
  EXPECT_EQ(std::memcmp(x.data(), y.data(), x.size()), 0);
}

}  // namespace
}  // namespace onsac::agents::test
