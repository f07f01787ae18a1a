// The rmsprop optimizer against the published RMSProp rules (Hinton's lecture 6e; Graves 2013 for
// the centred form; optax.rmsprop and torch.optim.RMSprop for eps placement, initial_scale,
// momentum and Nesterov), computed independently here in double precision; plus the Optimizer
// contract (state save/restore, reset, learning rate, no allocation) and the plugin module.
#include "rmsprop.hpp"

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

//   nu_t = d nu_{t-1} + (1 - d) g_t^2      (nu_0 = initial_scale)
//   mu_t = d mu_{t-1} + (1 - d) g_t        (centred; mu_0 = 0), var_t = nu_t - mu_t^2
//   r = var_t or nu_t
//   h = g_t / sqrt(r + eps)  (optax)   or   g_t / (sqrt(r) + eps)  (PyTorch)
//   b_t = momentum b_{t-1} + h  (b_0 = 0);  step = h, b_t, or h + momentum b_t (optax Nesterov)
//   theta_t = theta_{t-1} - lr * step
// The learning rate stays outside the buffer (PyTorch). `lr_in_trace` gives optax's order instead
// (b_t = momentum b_{t-1} + lr_t h, theta -= b_t), which differs once the rate changes; the
// negative control below must tell the two apart.
struct ReferenceRmsprop {
  RmspropOptions o;
  bool lr_in_trace = false;
  std::vector<double> nu, mu, b, b_abs;
  std::size_t t = 0;

  ReferenceRmsprop(std::size_t n, const RmspropOptions& options)
      : o(options), nu(n, options.initial_scale), mu(n), b(n), b_abs(n) {}

  void step(std::vector<double>& p, const std::vector<float>& g, double lr,
            std::vector<double>& scale) {
    ++t;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double gi = g[i];
      nu[i] = o.decay * nu[i] + (1.0 - o.decay) * gi * gi;
      double r = nu[i];
      if (o.centered) {
        mu[i] = o.decay * mu[i] + (1.0 - o.decay) * gi;
        r = nu[i] - mu[i] * mu[i];
      }
      const double denom = o.eps_in_sqrt ? std::sqrt(r + o.eps) : std::sqrt(r) + o.eps;
      const double h = gi / denom;
      const double h_abs = std::abs(gi) / denom;
      double d = h, d_abs = h_abs;
      if (o.momentum > 0.0 && lr_in_trace) {
        b[i] = o.momentum * b[i] + lr * h;
        b_abs[i] = o.momentum * b_abs[i] + lr * h_abs;
        scale[i] = std::abs(p[i]) + (o.nesterov ? lr * h_abs + o.momentum * b_abs[i] : b_abs[i]);
        p[i] -= o.nesterov ? lr * h + o.momentum * b[i] : b[i];
        continue;
      }
      if (o.momentum > 0.0) {
        b[i] = o.momentum * b[i] + h;
        b_abs[i] = o.momentum * b_abs[i] + h_abs;
        d = o.nesterov ? h + o.momentum * b[i] : b[i];
        d_abs = o.nesterov ? h_abs + o.momentum * b_abs[i] : b_abs[i];
      }
      scale[i] = std::abs(p[i]) + lr * d_abs;
      p[i] -= lr * d;
    }
  }
};

RmspropOptions options(double lr, double decay, double eps, bool eps_in_sqrt, double initial_scale,
                       double momentum, bool nesterov, bool centered) {
  RmspropOptions o;
  o.learning_rate = lr;
  o.decay = decay;
  o.eps = eps;
  o.eps_in_sqrt = eps_in_sqrt;
  o.initial_scale = initial_scale;
  o.momentum = momentum;
  o.nesterov = nesterov;
  o.centered = centered;
  return o;
}

struct Variant {
  const char* name;
  RmspropOptions options;
};
// Names the variant in failure messages (instead of its bytes).
void PrintTo(const Variant& v, std::ostream* os) { *os << v.name; }

const Variant kVariants[] = {
    {"onsac_actor", options(3e-4, 0.9, 1e-8, true, 0.0, 0.0, false, false)},
    {"pytorch_eps", options(1e-3, 0.99, 1e-8, false, 0.0, 0.0, false, false)},
    {"large_eps_in", options(1e-3, 0.9, 1e-4, true, 0.0, 0.0, false, false)},
    {"large_eps_out", options(1e-3, 0.9, 1e-4, false, 0.0, 0.0, false, false)},
    {"initial_scale", options(1e-3, 0.9, 1e-8, true, 0.5, 0.0, false, false)},
    {"momentum", options(1e-3, 0.9, 1e-8, true, 0.0, 0.9, false, false)},
    {"momentum_pytorch", options(1e-3, 0.9, 1e-8, false, 0.0, 0.5, false, false)},
    {"nesterov", options(1e-3, 0.9, 1e-8, true, 0.0, 0.9, true, false)},
    {"centered", options(1e-3, 0.9, 1e-8, true, 0.0, 0.0, false, true)},
    {"centered_pytorch", options(1e-3, 0.9, 1e-8, false, 0.0, 0.0, false, true)},
    {"centered_momentum", options(1e-3, 0.95, 1e-6, true, 0.1, 0.8, false, true)},
    {"centered_nesterov_pt", options(1e-3, 0.9, 1e-8, false, 0.0, 0.7, true, true)},
};

class RmspropVariant : public ::testing::TestWithParam<Variant> {};

// Every variant, 30 steps, from zero parameters (the update itself) and from random ones of the
// size of one update (applied in place).
TEST_P(RmspropVariant, MatchesPublishedRule) {
  const Sequence g = test::make_gradients();
  const Variant& v = GetParam();
  for (double amplitude : {0.0, v.options.learning_rate}) {
    Rmsprop o(test::kParams, v.options);
    ReferenceRmsprop ref(test::kParams, v.options);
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
// from the step it is set for; with momentum, PyTorch's order).
TEST_P(RmspropVariant, FollowsLearningRateSchedule) {
  const Sequence g = test::make_gradients();
  Rmsprop o(test::kParams, GetParam().options);
  ReferenceRmsprop ref(test::kParams, GetParam().options);
  RunSetup s;
  const double lr0 = GetParam().options.learning_rate;
  s.lr_at = [&](std::size_t t) { return lr0 * (1.0 - static_cast<double>(t) / 40.0); };
  const Comparison c = test::compare(o, ref, g, s);
  EXPECT_LT(c.max_error, kMaxRelativeError) << c;
  EXPECT_EQ(o.learning_rate(), s.lr_at(g.size() - 1));
}

INSTANTIATE_TEST_SUITE_P(Rmsprop, RmspropVariant, ::testing::ValuesIn(kVariants),
                         [](const auto& info) { return std::string(info.param.name); });

// ON-SAC's actor optimizer is the default: eps inside the square root, no momentum, not centred,
// accumulator at 0, so the first update is g / sqrt((1 - decay) g^2 + eps) per element.
TEST(Rmsprop, DefaultsAreTheOptaxOnes) {
  const RmspropOptions d;
  EXPECT_EQ(d.decay, 0.9);
  EXPECT_EQ(d.eps, 1e-8);
  EXPECT_TRUE(d.eps_in_sqrt);
  EXPECT_EQ(d.initial_scale, 0.0);
  EXPECT_EQ(d.momentum, 0.0);
  EXPECT_FALSE(d.centered);
  Rmsprop o(3, d);
  const float g[3] = {2.0f, -1e-4f, 0.0f};
  float p[3] = {0.0f, 0.0f, 0.0f};
  o.step(p, g);
  for (int i = 0; i < 3; ++i) {
    const double gi = g[i];
    const double expected = -1e-3 * gi / std::sqrt(0.1 * gi * gi + 1e-8);
    EXPECT_NEAR(p[i], expected, 1e-6 * std::abs(expected) + 1e-30) << i;
  }
}

// The comparison tells neighbouring rules apart: the harness is not blind.
TEST(Rmsprop, ComparisonDetectsOtherRules) {
  const Sequence g = test::make_gradients();
  const auto differs = [&](const RmspropOptions& impl, const RmspropOptions& reference) {
    Rmsprop opt(test::kParams, impl);
    ReferenceRmsprop ref(test::kParams, reference);
    return test::compare(opt, ref, g, RunSetup{}).max_error;
  };
  const RmspropOptions base = options(1e-3, 0.9, 1e-8, true, 0.0, 0.0, false, false);
  RmspropOptions other = base;
  other.eps_in_sqrt = false;  // eps placement (the tiny gradients make it matter)
  EXPECT_GT(differs(base, other), 0.1);
  other = base;
  other.centered = true;
  EXPECT_GT(differs(base, other), 0.1);
  other = base;
  other.initial_scale = 0.1;
  EXPECT_GT(differs(base, other), 0.1);
  RmspropOptions momentum = base;
  momentum.momentum = 0.9;
  other = momentum;
  other.nesterov = true;
  EXPECT_GT(differs(momentum, other), 0.1);
  {  // PyTorch's vs optax's place of the learning rate, under a schedule
    Rmsprop opt(test::kParams, momentum);
    ReferenceRmsprop ref(test::kParams, momentum);
    ref.lr_in_trace = true;
    RunSetup s;
    s.lr_at = [](std::size_t t) { return t < 10 ? 1e-3 : 2e-3; };
    EXPECT_GT(test::compare(opt, ref, g, s).max_error, 0.1);
    // ... which agree while the rate is constant
    Rmsprop opt2(test::kParams, momentum);
    ReferenceRmsprop ref2(test::kParams, momentum);
    ref2.lr_in_trace = true;
    EXPECT_LT(test::compare(opt2, ref2, g, RunSetup{}).max_error, kMaxRelativeError);
  }
}

test::Factory factory(const RmspropOptions& o) {
  return [o] { return std::make_unique<Rmsprop>(test::kParams, o); };
}

TEST(Rmsprop, SaveRestoreContinuesBitwise) {
  for (const Variant& v : kVariants) {
    SCOPED_TRACE(v.name);
    test::check_save_restore(factory(v.options));
  }
}

TEST(Rmsprop, LoadRejectsForeignBlobs) {
  const RmspropOptions plain;
  const RmspropOptions centered = options(1e-3, 0.9, 1e-8, true, 0.0, 0.0, false, true);
  const RmspropOptions momentum = options(1e-3, 0.9, 1e-8, true, 0.0, 0.5, false, false);
  const RmspropOptions both = options(1e-3, 0.9, 1e-8, true, 0.0, 0.5, false, true);
  for (const RmspropOptions& o : {plain, centered, momentum, both}) {
    std::vector<std::vector<std::byte>> foreign;
    foreign.push_back(test::save(Rmsprop(test::kParams * 2, o)));  // another size
    for (const RmspropOptions& other : {plain, centered, momentum, both}) {
      if (other.centered != o.centered || other.momentum != o.momentum) {
        foreign.push_back(test::save(Rmsprop(test::kParams, other)));  // other state arrays
      }
    }
    {  // another plugin with a one-array layout
      const std::vector<float> zeros(test::kParams, 0.0f);
      const StateKind sgd{"sgd", 1, 0, test::kParams, 1};
      std::vector<std::byte> blob(state_blob_bytes(sgd));
      write_state_blob(blob.data(), sgd, 3, {std::span<const float>(zeros)});
      foreign.push_back(blob);
    }
    test::check_load_rejects(factory(o), foreign);
  }
}

TEST(Rmsprop, ResetReproducesFreshTrajectory) {
  for (const Variant& v : kVariants) {
    SCOPED_TRACE(v.name);
    test::check_reset(factory(v.options));
  }
}

TEST(Rmsprop, StepAllocatesNothing) {
  const Sequence g = test::make_gradients();
  for (const Variant& v : kVariants) {
    Rmsprop o(test::kParams, v.options);
    std::vector<float> p(test::kParams, 0.5f);
    const long before = test::g_allocations.load();
    for (const auto& gt : g) o.step(p.data(), gt.data());
    EXPECT_EQ(test::g_allocations.load(), before) << v.name;
  }
}

TEST(Rmsprop, RejectsInvalidOptions) {
  const auto bad = [](auto edit) {
    RmspropOptions o;
    edit(o);
    EXPECT_THROW(Rmsprop(4, o), std::invalid_argument);
  };
  bad([](RmspropOptions& o) { o.learning_rate = 0.0; });
  bad([](RmspropOptions& o) { o.decay = 1.0; });
  bad([](RmspropOptions& o) { o.decay = -0.1; });
  bad([](RmspropOptions& o) { o.eps = 0.0; });
  bad([](RmspropOptions& o) { o.initial_scale = -1.0; });
  bad([](RmspropOptions& o) { o.momentum = 1.0; });
  bad([](RmspropOptions& o) { o.nesterov = true; });  // without momentum
  bad([](RmspropOptions& o) { o.eps = NAN; });
  EXPECT_NO_THROW(Rmsprop(4, options(1e-3, 0.0, 1e-8, false, 0.0, 0.5, true, true)));
}

// An optimizer of no parameters is degenerate but consistent: it steps, counts and round-trips its
// (header-only) state, and refuses the state of a non-empty one.
TEST(Rmsprop, ZeroSizeIsConsistent) {
  Rmsprop o(0, options(1e-3, 0.9, 1e-8, true, 0.0, 0.5, false, true));
  o.step(nullptr, nullptr);
  EXPECT_EQ(o.step_count(), 1u);
  const auto blob = test::save(o);
  EXPECT_EQ(blob.size(), kStateHeaderBytes);
  Rmsprop fresh(0, options(1e-3, 0.9, 1e-8, true, 0.0, 0.5, false, true));
  EXPECT_TRUE(fresh.load_state(blob.data(), blob.size()));
  EXPECT_EQ(fresh.step_count(), 1u);
  const auto other = test::save(Rmsprop(1, options(1e-3, 0.9, 1e-8, true, 0.0, 0.5, false, true)));
  EXPECT_FALSE(fresh.load_state(other.data(), other.size()));
}

// ---- the plugin module, through its C entry ----

TEST(RmspropPlugin, EntryDescribesThePlugin) {
  test::PluginModule module(ONSAC_OPTIM_PLUGIN_FILE);
  ASSERT_NE(module.info(), nullptr) << module.error();
  test::check_plugin_info(*module.info(), "rmsprop",
                          {{"learning_rate", ONSAC_PARAM_FLOAT, 1e-3},
                           {"decay", ONSAC_PARAM_FLOAT, 0.9},
                           {"eps", ONSAC_PARAM_FLOAT, 1e-8},
                           {"eps_in_sqrt", ONSAC_PARAM_BOOL, 1.0},
                           {"initial_scale", ONSAC_PARAM_FLOAT, 0.0},
                           {"momentum", ONSAC_PARAM_FLOAT, 0.0},
                           {"nesterov", ONSAC_PARAM_BOOL, 0.0},
                           {"centered", ONSAC_PARAM_BOOL, 0.0}});
  EXPECT_TRUE(module.info()->params[1].flags & ONSAC_PARAM_MAX_EXCLUSIVE);  // decay < 1
  EXPECT_TRUE(module.info()->params[2].flags & ONSAC_PARAM_MIN_EXCLUSIVE);  // eps > 0
}

TEST(RmspropPlugin, CreatesStepsAndDestroys) {
  test::PluginModule module(ONSAC_OPTIM_PLUGIN_FILE);
  ASSERT_NE(module.info(), nullptr) << module.error();
  const onsac_plugin_info& info = *module.info();
  const auto values = test::request_values(info, {{"learning_rate", 3e-4},
                                                  {"decay", 0.95},
                                                  {"eps", 1e-6},
                                                  {"eps_in_sqrt", 0.0},
                                                  {"initial_scale", 0.01},
                                                  {"momentum", 0.5},
                                                  {"nesterov", 1.0},
                                                  {"centered", 1.0}});
  test::Created made = test::create(info, values, test::kParams);
  ASSERT_NE(made.object, nullptr) << made.error;
  Rmsprop direct(test::kParams, options(3e-4, 0.95, 1e-6, false, 0.01, 0.5, true, true));
  test::check_same_trajectory(*made.object, direct);
  info.destroy(made.object);

  // and with the defaults, ON-SAC's actor optimizer
  made = test::create(info, test::request_values(info, {}), test::kParams);
  ASSERT_NE(made.object, nullptr) << made.error;
  Rmsprop defaults(test::kParams, RmspropOptions{});
  test::check_same_trajectory(*made.object, defaults);
  info.destroy(made.object);
}

TEST(RmspropPlugin, CreateReportsInvalidCombination) {
  test::PluginModule module(ONSAC_OPTIM_PLUGIN_FILE);
  ASSERT_NE(module.info(), nullptr) << module.error();
  const onsac_plugin_info& info = *module.info();
  test::Created made = test::create(info, test::request_values(info, {{"nesterov", 1.0}}), 8);
  EXPECT_EQ(made.object, nullptr);
  EXPECT_NE(made.error.find("nesterov"), std::string::npos) << made.error;
}

}  // namespace
}  // namespace onsac::optim
