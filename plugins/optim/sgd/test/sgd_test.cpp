// The sgd optimizer against PyTorch's SGD update rule (torch.optim.SGD documentation, algorithm
// box, weight_decay = 0), computed independently here in double precision; plus the Optimizer
// contract (state save/restore, reset, learning rate, no allocation) and the plugin module.
#include "sgd.hpp"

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

// torch.optim.SGD:
//   if momentum != 0:  b_1 = g_1;  b_t = momentum * b_{t-1} + (1 - dampening) * g_t   (t > 1)
//                      g = g_t + momentum * b_t (nesterov)  or  g = b_t
//   theta_t = theta_{t-1} - lr * g
// `first_dampened` turns the t = 1 case into b_1 = (1 - dampening) g_1, a plausible mistake the
// negative control below must tell apart.
struct ReferenceSgd {
  double momentum, dampening;
  bool nesterov;
  bool first_dampened = false;
  std::vector<double> b, b_abs;
  std::size_t t = 0;

  ReferenceSgd(std::size_t n, const SgdOptions& o)
      : momentum(o.momentum), dampening(o.dampening), nesterov(o.nesterov), b(n), b_abs(n) {}

  void step(std::vector<double>& p, const std::vector<float>& g, double lr,
            std::vector<double>& scale) {
    ++t;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double gi = g[i];
      double d = gi, d_abs = std::abs(gi);
      if (momentum != 0.0) {
        if (t == 1) {
          const double k = first_dampened ? 1.0 - dampening : 1.0;
          b[i] = k * gi;
          b_abs[i] = k * std::abs(gi);
        } else {
          b[i] = momentum * b[i] + (1.0 - dampening) * gi;
          b_abs[i] = momentum * b_abs[i] + (1.0 - dampening) * std::abs(gi);
        }
        d = nesterov ? gi + momentum * b[i] : b[i];
        d_abs = nesterov ? std::abs(gi) + momentum * b_abs[i] : b_abs[i];
      }
      scale[i] = std::abs(p[i]) + lr * d_abs;
      p[i] -= lr * d;
    }
  }
};

SgdOptions options(double lr, double momentum, bool nesterov, double dampening) {
  SgdOptions o;
  o.learning_rate = lr;
  o.momentum = momentum;
  o.nesterov = nesterov;
  o.dampening = dampening;
  return o;
}

struct Variant {
  const char* name;
  SgdOptions options;
};
// Names the variant in failure messages (instead of its bytes).
void PrintTo(const Variant& v, std::ostream* os) { *os << v.name; }

const Variant kVariants[] = {
    {"plain", options(0.01, 0.0, false, 0.0)},
    {"plain_dampening_ignored", options(0.01, 0.0, false, 0.5)},
    {"momentum", options(0.01, 0.9, false, 0.0)},
    {"momentum_dampening", options(0.02, 0.8, false, 0.3)},
    {"momentum_full_dampening", options(0.02, 0.5, false, 1.0)},
    {"nesterov", options(0.01, 0.9, true, 0.0)},
    {"nesterov_low_momentum", options(0.05, 0.3, true, 0.0)},
};

class SgdVariant : public ::testing::TestWithParam<Variant> {};

// Every variant, 30 steps, zero parameters (the update itself) and random ones (applied in place).
TEST_P(SgdVariant, MatchesTorchRule) {
  const Sequence g = test::make_gradients();
  for (double amplitude : {0.0, 0.05}) {
    Sgd o(test::kParams, GetParam().options);
    ReferenceSgd ref(test::kParams, GetParam().options);
    RunSetup s;
    s.param_amplitude = amplitude;
    const Comparison c = test::compare(o, ref, g, s);
    EXPECT_LT(c.max_error, kMaxRelativeError) << "amplitude " << amplitude << ": " << c;
    test::record_error(amplitude == 0.0 ? "max_error_zero_params" : "max_error_random_params", c);
    EXPECT_GT(c.nonzero_checked, g.size() * test::kParams / 2);
    EXPECT_EQ(o.step_count(), g.size());
  }
}

// A learning rate changed between steps (PPO-style linear annealing) takes effect at once (the
// reference uses the new rate from the step it is set for).
TEST_P(SgdVariant, FollowsLearningRateSchedule) {
  const Sequence g = test::make_gradients();
  Sgd o(test::kParams, GetParam().options);
  ReferenceSgd ref(test::kParams, GetParam().options);
  RunSetup s;
  const double lr0 = GetParam().options.learning_rate;
  s.lr_at = [&](std::size_t t) { return lr0 * (1.0 - static_cast<double>(t) / 40.0); };
  const Comparison c = test::compare(o, ref, g, s);
  EXPECT_LT(c.max_error, kMaxRelativeError) << c;
  EXPECT_EQ(o.learning_rate(), s.lr_at(g.size() - 1));
}

INSTANTIATE_TEST_SUITE_P(Sgd, SgdVariant, ::testing::ValuesIn(kVariants),
                         [](const auto& info) { return std::string(info.param.name); });

// The comparison tells neighbouring rules apart: the harness is not blind.
TEST(Sgd, ComparisonDetectsOtherRules) {
  const Sequence g = test::make_gradients();
  {  // PyTorch's undampened first buffer vs a dampened one
    const SgdOptions o = options(0.02, 0.8, false, 0.3);
    Sgd opt(test::kParams, o);
    ReferenceSgd ref(test::kParams, o);
    ref.first_dampened = true;
    EXPECT_GT(test::compare(opt, ref, g, RunSetup{}).max_error, 0.1);
  }
  {  // Nesterov vs plain momentum
    Sgd opt(test::kParams, options(0.01, 0.9, true, 0.0));
    ReferenceSgd ref(test::kParams, options(0.01, 0.9, false, 0.0));
    EXPECT_GT(test::compare(opt, ref, g, RunSetup{}).max_error, 0.1);
  }
}

test::Factory factory(const SgdOptions& o) {
  return [o] { return std::make_unique<Sgd>(test::kParams, o); };
}

TEST(Sgd, SaveRestoreContinuesBitwise) {
  test::check_save_restore(factory(options(0.01, 0.9, false, 0.2)));
  test::check_save_restore(factory(options(0.01, 0.9, true, 0.0)));
  test::check_save_restore(factory(options(0.01, 0.0, false, 0.0)));  // no state but the count
}

// Saved at step 0 (before the first buffer is formed) and restored, the first-step rule still
// applies.
TEST(Sgd, SaveRestoreAtStepZero) {
  test::check_save_restore(factory(options(0.01, 0.9, false, 0.5)), 0);
}

TEST(Sgd, LoadRejectsForeignBlobs) {
  const SgdOptions o = options(0.01, 0.9, false, 0.0);
  std::vector<std::vector<std::byte>> foreign;
  foreign.push_back(test::save(Sgd(test::kParams + 1, o)));                       // another size
  foreign.push_back(test::save(Sgd(test::kParams, options(0.01, 0, false, 0))));  // no buffer
  {  // another plugin with the same layout
    const std::vector<float> zeros(test::kParams, 0.0f);
    const StateKind adam{"adam", 1, 1, test::kParams, 1};
    std::vector<std::byte> blob(state_blob_bytes(adam));
    write_state_blob(blob.data(), adam, 3, {std::span<const float>(zeros)});
    foreign.push_back(blob);
  }
  test::check_load_rejects(factory(o), foreign);
  // and the stateless variant refuses a blob with a buffer
  Sgd plain(test::kParams, options(0.01, 0.0, false, 0.0));
  const auto with_buffer = test::save(Sgd(test::kParams, o));
  EXPECT_FALSE(plain.load_state(with_buffer.data(), with_buffer.size()));
}

TEST(Sgd, ResetReproducesFreshTrajectory) {
  test::check_reset(factory(options(0.01, 0.9, false, 0.3)));
  test::check_reset(factory(options(0.01, 0.9, true, 0.0)));
}

TEST(Sgd, StepAllocatesNothing) {
  const Sequence g = test::make_gradients();
  for (const Variant& v : kVariants) {
    Sgd o(test::kParams, v.options);
    std::vector<float> p(test::kParams, 0.0f);
    const long before = test::g_allocations.load();
    for (const auto& gt : g) o.step(p.data(), gt.data());
    EXPECT_EQ(test::g_allocations.load(), before) << v.name;
  }
}

TEST(Sgd, RejectsInvalidOptions) {
  EXPECT_THROW(Sgd(4, options(0.0, 0.0, false, 0.0)), std::invalid_argument);
  EXPECT_THROW(Sgd(4, options(-1.0, 0.0, false, 0.0)), std::invalid_argument);
  EXPECT_THROW(Sgd(4, options(NAN, 0.0, false, 0.0)), std::invalid_argument);
  EXPECT_THROW(Sgd(4, options(0.1, 1.0, false, 0.0)), std::invalid_argument);
  EXPECT_THROW(Sgd(4, options(0.1, -0.1, false, 0.0)), std::invalid_argument);
  EXPECT_THROW(Sgd(4, options(0.1, 0.5, false, 1.5)), std::invalid_argument);
  EXPECT_THROW(Sgd(4, options(0.1, 0.0, true, 0.0)), std::invalid_argument);  // no momentum
  EXPECT_THROW(Sgd(4, options(0.1, 0.9, true, 0.1)), std::invalid_argument);  // dampening
  EXPECT_NO_THROW(Sgd(4, options(0.1, 0.9, true, 0.0)));
}

// An optimizer of no parameters is degenerate but consistent: it steps, counts and round-trips its
// (header-only) state, and refuses the state of a non-empty one.
TEST(Sgd, ZeroSizeIsConsistent) {
  Sgd o(0, options(0.01, 0.9, false, 0.0));
  o.step(nullptr, nullptr);
  EXPECT_EQ(o.step_count(), 1u);
  const auto blob = test::save(o);
  EXPECT_EQ(blob.size(), kStateHeaderBytes);
  Sgd fresh(0, options(0.01, 0.9, false, 0.0));
  EXPECT_TRUE(fresh.load_state(blob.data(), blob.size()));
  EXPECT_EQ(fresh.step_count(), 1u);
  const auto other = test::save(Sgd(1, options(0.01, 0.9, false, 0.0)));
  EXPECT_FALSE(fresh.load_state(other.data(), other.size()));
}

// ---- the plugin module, through its C entry ----

TEST(SgdPlugin, EntryDescribesThePlugin) {
  test::PluginModule module(ONSAC_OPTIM_PLUGIN_FILE);
  ASSERT_NE(module.info(), nullptr) << module.error();
  test::check_plugin_info(*module.info(), "sgd",
                          {{"learning_rate", ONSAC_PARAM_FLOAT, 1e-3},
                           {"momentum", ONSAC_PARAM_FLOAT, 0.0},
                           {"nesterov", ONSAC_PARAM_BOOL, 0.0},
                           {"dampening", ONSAC_PARAM_FLOAT, 0.0}});
  const onsac_param_spec& lr = module.info()->params[0];
  EXPECT_EQ(lr.min_value, 0.0);
  EXPECT_TRUE(lr.flags & ONSAC_PARAM_MIN_EXCLUSIVE);
  const onsac_param_spec& momentum = module.info()->params[1];
  EXPECT_EQ(momentum.max_value, 1.0);
  EXPECT_TRUE(momentum.flags & ONSAC_PARAM_MAX_EXCLUSIVE);
}

TEST(SgdPlugin, CreatesStepsAndDestroys) {
  test::PluginModule module(ONSAC_OPTIM_PLUGIN_FILE);
  ASSERT_NE(module.info(), nullptr) << module.error();
  const onsac_plugin_info& info = *module.info();
  const auto values =
      test::request_values(info, {{"learning_rate", 0.02}, {"momentum", 0.7}, {"nesterov", 1.0}});
  test::Created made = test::create(info, values, test::kParams);
  ASSERT_NE(made.object, nullptr) << made.error;
  Sgd direct(test::kParams, options(0.02, 0.7, true, 0.0));
  test::check_same_trajectory(*made.object, direct);
  info.destroy(made.object);
}

TEST(SgdPlugin, CreateReportsInvalidCombination) {
  test::PluginModule module(ONSAC_OPTIM_PLUGIN_FILE);
  ASSERT_NE(module.info(), nullptr) << module.error();
  const onsac_plugin_info& info = *module.info();
  test::Created made = test::create(info, test::request_values(info, {{"nesterov", 1.0}}), 8);
  EXPECT_EQ(made.object, nullptr);
  EXPECT_NE(made.error.find("nesterov"), std::string::npos) << made.error;
  // A request that lacks a parameter is a host bug; create() reports it instead of throwing.
  auto values = test::request_values(info, {});
  values.pop_back();
  made = test::create(info, values, 8);
  EXPECT_EQ(made.object, nullptr);
  EXPECT_NE(made.error.find("dampening"), std::string::npos) << made.error;
}

}  // namespace
}  // namespace onsac::optim
