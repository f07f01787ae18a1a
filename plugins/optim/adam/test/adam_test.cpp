// The adam optimizer against the published Adam / AdamW update rules (Kingma & Ba 2015, Alg. 1;
// Loshchilov & Hutter 2019 decoupled weight decay; optax.scale_by_adam with eps_root), computed
// independently here in double precision; plus the Optimizer contract (state save/restore, reset,
// learning rate, no allocation) and the plugin module.
#include "adam.hpp"

#include "common/state_blob.hpp"
#include "common/test/alloc_counter.hpp"
#include "common/test/optim_test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace onsac::optim {
namespace {

using test::Comparison;
using test::kMaxRelativeError;
using test::RunSetup;
using test::Sequence;

// Adam as in the paper's Algorithm 1 with optax's eps_root, and AdamW's decoupled decay:
//   m_t = b1 m_{t-1} + (1 - b1) g_t,  v_t = b2 v_{t-1} + (1 - b2) g_t^2
//   m^ = m_t / (1 - b1^t),  v^ = v_t / (1 - b2^t)        (or m_t, v_t without bias correction)
//   theta_t = theta_{t-1} - lr * (m^ / (sqrt(v^ + eps_root) + eps) + wd * theta_{t-1})
// `coupled_decay` turns the decay into Adam's L2 form (g_t += wd * theta_{t-1} before the moments),
// which the negative control below must tell apart from the decoupled one.
struct ReferenceAdam {
  AdamOptions o;
  bool coupled_decay = false;
  std::vector<double> m, v, m_abs;
  std::size_t t = 0;

  ReferenceAdam(std::size_t n, const AdamOptions& options) : o(options), m(n), v(n), m_abs(n) {}

  void step(std::vector<double>& p, const std::vector<float>& g, double lr,
            std::vector<double>& scale) {
    ++t;
    const double bc1 = o.bias_correction ? 1.0 - std::pow(o.b1, static_cast<double>(t)) : 1.0;
    const double bc2 = o.bias_correction ? 1.0 - std::pow(o.b2, static_cast<double>(t)) : 1.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double gi = coupled_decay ? g[i] + o.weight_decay * p[i] : g[i];
      const double wd = coupled_decay ? 0.0 : o.weight_decay;
      m[i] = o.b1 * m[i] + (1.0 - o.b1) * gi;
      v[i] = o.b2 * v[i] + (1.0 - o.b2) * gi * gi;
      m_abs[i] = o.b1 * m_abs[i] + (1.0 - o.b1) * std::abs(gi);
      const double denom = std::sqrt(v[i] / bc2 + o.eps_root) + o.eps;
      const double u = (m[i] / bc1) / denom;
      const double u_abs = (m_abs[i] / bc1) / denom;
      scale[i] = std::abs(p[i]) + lr * (u_abs + wd * std::abs(p[i]));
      p[i] -= lr * (u + wd * p[i]);
    }
  }
};

AdamOptions options(double lr, double b1, double b2, double eps, double eps_root, bool bc,
                    double wd) {
  AdamOptions o;
  o.learning_rate = lr;
  o.b1 = b1;
  o.b2 = b2;
  o.eps = eps;
  o.eps_root = eps_root;
  o.bias_correction = bc;
  o.weight_decay = wd;
  return o;
}

struct Variant {
  const char* name;
  AdamOptions options;
  double param_amplitude;
};
// Names the variant in failure messages (instead of its bytes).
void PrintTo(const Variant& v, std::ostream* os) { *os << v.name; }

const Variant kVariants[] = {
    {"default", options(3e-4, 0.9, 0.999, 1e-8, 0.0, true, 0.0), 0.0},
    {"b1_099", options(1e-3, 0.99, 0.999, 1e-8, 0.0, true, 0.0), 0.0},
    {"no_bias_correction", options(1e-3, 0.9, 0.999, 1e-8, 0.0, false, 0.0), 0.0},
    {"eps_root", options(1e-3, 0.9, 0.99, 1e-6, 1e-8, true, 0.0), 0.0},
    {"large_eps", options(1e-3, 0.8, 0.95, 1e-2, 0.0, true, 0.0), 0.0},
    {"weight_decay", options(0.1, 0.9, 0.999, 1e-8, 0.0, true, 2.0), 1.0},
    {"weight_decay_no_bc", options(0.05, 0.9, 0.99, 1e-8, 1e-10, false, 4.0), 0.5},
};

class AdamVariant : public ::testing::TestWithParam<Variant> {};

// Every variant, 30 steps. Without weight decay the rule does not read the parameters: zero ones
// give the update itself, small random ones (of the size of one update) check it is applied in
// place. With weight decay the parameters are O(1) and lr * wd is large, so the decay term is as
// large as the Adam term.
TEST_P(AdamVariant, MatchesPublishedRule) {
  const Sequence g = test::make_gradients();
  const Variant& v = GetParam();
  const double amplitudes[] = {v.param_amplitude > 0.0 ? 0.0 : v.options.learning_rate,
                               v.param_amplitude};
  for (double amplitude : amplitudes) {
    Adam o(test::kParams, v.options);
    ReferenceAdam ref(test::kParams, v.options);
    RunSetup s;
    s.param_amplitude = amplitude;
    const Comparison c = test::compare(o, ref, g, s);
    EXPECT_LT(c.max_error, kMaxRelativeError) << "amplitude " << amplitude << ": " << c;
    test::record_error(amplitude == 0.0 ? "max_error_zero_params" : "max_error_random_params", c);
    EXPECT_GT(c.nonzero_checked, g.size() * test::kParams / 2);
    EXPECT_EQ(o.step_count(), g.size());
  }
}

// A learning rate changed between steps takes effect at once (the reference uses the new rate
// from the step it is set for).
TEST_P(AdamVariant, FollowsLearningRateSchedule) {
  const Sequence g = test::make_gradients();
  Adam o(test::kParams, GetParam().options);
  ReferenceAdam ref(test::kParams, GetParam().options);
  RunSetup s;
  s.param_amplitude = GetParam().param_amplitude;
  const double lr0 = GetParam().options.learning_rate;
  s.lr_at = [&](std::size_t t) { return lr0 * (1.0 - static_cast<double>(t) / 40.0); };
  const Comparison c = test::compare(o, ref, g, s);
  EXPECT_LT(c.max_error, kMaxRelativeError) << c;
  EXPECT_EQ(o.learning_rate(), s.lr_at(g.size() - 1));
}

INSTANTIATE_TEST_SUITE_P(Adam, AdamVariant, ::testing::ValuesIn(kVariants),
                         [](const auto& info) { return std::string(info.param.name); });

// The comparison tells neighbouring rules apart: the harness is not blind.
TEST(Adam, ComparisonDetectsOtherRules) {
  const Sequence g = test::make_gradients();
  {  // bias correction on vs off
    AdamOptions with = options(1e-3, 0.9, 0.999, 1e-8, 0.0, true, 0.0);
    AdamOptions without = with;
    without.bias_correction = false;
    Adam opt(test::kParams, with);
    ReferenceAdam ref(test::kParams, without);
    EXPECT_GT(test::compare(opt, ref, g, RunSetup{}).max_error, 0.1);
  }
  {  // decoupled (AdamW) vs L2 weight decay
    const AdamOptions o = options(0.1, 0.9, 0.999, 1e-8, 0.0, true, 2.0);
    Adam opt(test::kParams, o);
    ReferenceAdam ref(test::kParams, o);
    ref.coupled_decay = true;
    RunSetup s;
    s.param_amplitude = 1.0;
    EXPECT_GT(test::compare(opt, ref, g, s).max_error, 0.1);
  }
  {  // eps_root inside the square root vs the same value outside
    Adam opt(test::kParams, options(1e-3, 0.9, 0.999, 1e-8, 1e-6, true, 0.0));
    ReferenceAdam ref(test::kParams, options(1e-3, 0.9, 0.999, 1e-6 + 1e-8, 0.0, true, 0.0));
    EXPECT_GT(test::compare(opt, ref, g, RunSetup{}).max_error, 0.1);
  }
}

test::Factory factory(const AdamOptions& o) {
  return [o] { return std::make_unique<Adam>(test::kParams, o); };
}

TEST(Adam, SaveRestoreContinuesBitwise) {
  test::check_save_restore(factory(AdamOptions{}));
  test::check_save_restore(factory(options(0.1, 0.9, 0.99, 1e-8, 1e-10, true, 2.0)));
  test::check_save_restore(factory(AdamOptions{}), 1);
}

TEST(Adam, LoadRejectsForeignBlobs) {
  std::vector<std::vector<std::byte>> foreign;
  foreign.push_back(test::save(Adam(test::kParams - 1, AdamOptions{})));  // another size
  {  // another plugin with the same layout (two arrays of the same size)
    const std::vector<float> zeros(test::kParams, 0.0f);
    const StateKind other{"rmsprop", 1, 0, test::kParams, 2};
    std::vector<std::byte> blob(state_blob_bytes(other));
    write_state_blob(blob.data(), other, 3,
                     {std::span<const float>(zeros), std::span<const float>(zeros)});
    foreign.push_back(blob);
  }
  test::check_load_rejects(factory(AdamOptions{}), foreign);
}

TEST(Adam, ResetReproducesFreshTrajectory) {
  test::check_reset(factory(AdamOptions{}));
  test::check_reset(factory(options(0.05, 0.9, 0.99, 1e-8, 0.0, false, 1.0)));
}

TEST(Adam, StepAllocatesNothing) {
  const Sequence g = test::make_gradients();
  for (const Variant& v : kVariants) {
    Adam o(test::kParams, v.options);
    std::vector<float> p(test::kParams, 0.5f);
    const long before = test::g_allocations.load();
    for (const auto& gt : g) o.step(p.data(), gt.data());
    EXPECT_EQ(test::g_allocations.load(), before) << v.name;
  }
}

TEST(Adam, RejectsInvalidOptions) {
  const auto bad = [](auto edit) {
    AdamOptions o;
    edit(o);
    EXPECT_THROW(Adam(4, o), std::invalid_argument);
  };
  bad([](AdamOptions& o) { o.learning_rate = 0.0; });
  bad([](AdamOptions& o) { o.learning_rate = INFINITY; });
  bad([](AdamOptions& o) { o.b1 = 1.0; });
  bad([](AdamOptions& o) { o.b1 = -0.5; });
  bad([](AdamOptions& o) { o.b2 = 1.0; });
  bad([](AdamOptions& o) { o.eps = 0.0; });
  bad([](AdamOptions& o) { o.eps_root = -1e-9; });
  bad([](AdamOptions& o) { o.weight_decay = -0.1; });
  bad([](AdamOptions& o) { o.b2 = NAN; });
  EXPECT_NO_THROW(Adam(4, options(1e-3, 0.0, 0.0, 1e-8, 0.0, false, 0.0)));
}

// An optimizer of no parameters is degenerate but consistent: it steps, counts and round-trips its
// (header-only) state, and refuses the state of a non-empty one.
TEST(Adam, ZeroSizeIsConsistent) {
  Adam o(0, AdamOptions{});
  o.step(nullptr, nullptr);
  EXPECT_EQ(o.step_count(), 1u);
  const auto blob = test::save(o);
  EXPECT_EQ(blob.size(), kStateHeaderBytes);
  Adam fresh(0, AdamOptions{});
  EXPECT_TRUE(fresh.load_state(blob.data(), blob.size()));
  EXPECT_EQ(fresh.step_count(), 1u);
  const auto other = test::save(Adam(1, AdamOptions{}));
  EXPECT_FALSE(fresh.load_state(other.data(), other.size()));
}

// ---- the plugin module, through its C entry ----

TEST(AdamPlugin, EntryDescribesThePlugin) {
  test::PluginModule module(ONSAC_OPTIM_PLUGIN_FILE);
  ASSERT_NE(module.info(), nullptr) << module.error();
  test::check_plugin_info(*module.info(), "adam",
                          {{"learning_rate", ONSAC_PARAM_FLOAT, 1e-3},
                           {"b1", ONSAC_PARAM_FLOAT, 0.9},
                           {"b2", ONSAC_PARAM_FLOAT, 0.999},
                           {"eps", ONSAC_PARAM_FLOAT, 1e-8},
                           {"eps_root", ONSAC_PARAM_FLOAT, 0.0},
                           {"bias_correction", ONSAC_PARAM_BOOL, 1.0},
                           {"weight_decay", ONSAC_PARAM_FLOAT, 0.0}});
  const onsac_param_spec& b2 = module.info()->params[2];
  EXPECT_EQ(b2.min_value, 0.0);
  EXPECT_EQ(b2.max_value, 1.0);
  EXPECT_TRUE(b2.flags & ONSAC_PARAM_MAX_EXCLUSIVE);
  EXPECT_TRUE(module.info()->params[3].flags & ONSAC_PARAM_MIN_EXCLUSIVE);  // eps > 0
}

TEST(AdamPlugin, CreatesStepsAndDestroys) {
  test::PluginModule module(ONSAC_OPTIM_PLUGIN_FILE);
  ASSERT_NE(module.info(), nullptr) << module.error();
  const onsac_plugin_info& info = *module.info();
  const auto values = test::request_values(info, {{"learning_rate", 0.01},
                                                  {"b1", 0.8},
                                                  {"b2", 0.99},
                                                  {"eps", 1e-6},
                                                  {"eps_root", 1e-9},
                                                  {"bias_correction", 0.0},
                                                  {"weight_decay", 0.5}});
  test::Created made = test::create(info, values, test::kParams);
  ASSERT_NE(made.object, nullptr) << made.error;
  Adam direct(test::kParams, options(0.01, 0.8, 0.99, 1e-6, 1e-9, false, 0.5));
  test::check_same_trajectory(*made.object, direct);
  info.destroy(made.object);
}

TEST(AdamPlugin, CreateReportsErrors) {
  test::PluginModule module(ONSAC_OPTIM_PLUGIN_FILE);
  ASSERT_NE(module.info(), nullptr) << module.error();
  const onsac_plugin_info& info = *module.info();
  // Out of range (the host checks this first; the class checks again).
  test::Created made = test::create(info, test::request_values(info, {{"b1", 1.0}}), 8);
  EXPECT_EQ(made.object, nullptr);
  EXPECT_NE(made.error.find("b1"), std::string::npos) << made.error;
  auto values = test::request_values(info, {});
  values[5].type = ONSAC_PARAM_FLOAT;  // bias_correction with the wrong type: a host bug
  made = test::create(info, values, 8);
  EXPECT_EQ(made.object, nullptr);
  EXPECT_NE(made.error.find("bias_correction"), std::string::npos) << made.error;
}

}  // namespace
}  // namespace onsac::optim
