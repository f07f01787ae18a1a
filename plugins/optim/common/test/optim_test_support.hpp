// Test support shared by the optimizer tests: gradient sequences, the error measure, the checks of
// the Optimizer contract that do not depend on the update rule (save/restore, reset, learning
// rate), and a check of a plugin module through its C entry. The update rules themselves are
// computed independently inside each optimizer's test.
#pragma once

#include "common/state_blob.hpp"

#include <onsac/plugin.h>
#include <onsac/abi.hpp>
#include <onsac/optimizer.hpp>

#include <dlfcn.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <map>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

namespace onsac::optim::test {

// splitmix64: a tiny deterministic generator, so the sequences do not depend on the standard
// library's distributions.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : s_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (s_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

 private:
  std::uint64_t s_;
};

constexpr std::size_t kParams = 300;  // parameters per test
constexpr std::size_t kSteps = 30;    // update steps per test

using Sequence = std::vector<std::vector<float>>;  // [step][parameter]

// Gradients that exercise the rules: element i follows one of five patterns,
//   i % 5 == 0: random sign, magnitude log-uniform in [1e-3, 10]
//   i % 5 == 1: constant sign (by element), magnitude log-uniform in [1e-2, 1]
//   i % 5 == 2: alternating sign, slowly growing magnitude
//   i % 5 == 3: sparse: exactly 0 with probability 1/2, otherwise as pattern 0
//   i % 5 == 4: tiny magnitudes in [1e-6, 1e-4] (comparable to sqrt(eps)), random sign
// and every element's gradient is exactly 0 at step 7 (and the first 3 elements stay 0 throughout).
inline Sequence make_gradients(std::size_t n = kParams, std::size_t steps = kSteps,
                               std::uint64_t seed = 12345) {
  Rng rng(seed);
  Sequence g(steps, std::vector<float>(n, 0.0f));
  for (std::size_t t = 0; t < steps; ++t) {
    for (std::size_t i = 3; i < n; ++i) {
      const double sign = rng.uniform() < 0.5 ? -1.0 : 1.0;
      double v = 0.0;
      switch (i % 5) {
        case 0:
          v = sign * std::pow(10.0, rng.uniform(-3.0, 1.0));
          break;
        case 1:
          v = ((i / 5) % 2 ? 1.0 : -1.0) * std::pow(10.0, rng.uniform(-2.0, 0.0));
          break;
        case 2:
          v = (t % 2 ? 1.0 : -1.0) * (0.1 + 0.05 * static_cast<double>(t)) * rng.uniform(0.5, 1.5);
          break;
        case 3:
          v = rng.uniform() < 0.5 ? 0.0 : sign * std::pow(10.0, rng.uniform(-3.0, 1.0));
          break;
        default:
          v = sign * std::pow(10.0, rng.uniform(-6.0, -4.0));
          break;
      }
      g[t][i] = t == 7 ? 0.0f : static_cast<float>(v);
    }
  }
  return g;
}

// Parameters handed to step() at step t (same values for the optimizer and the reference).
inline std::vector<float> make_params(std::size_t n, double amplitude, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<float> p(n);
  for (float& x : p) x = static_cast<float>(rng.uniform(-amplitude, amplitude));
  return p;
}

// Relative error of a float result against a double reference:
//   |x - ref| / max(|ref|, floor)
// where `floor` is the magnitude below which float32 cannot resolve the result relatively; each
// test explains the floor it uses.
inline double relative_error(float x, double ref, double floor) {
  return std::abs(static_cast<double>(x) - ref) / std::max(std::abs(ref), floor);
}

// ---- comparison with an independent reference ----

// What a test's reference implements: one step in double precision on `p` with gradient `g` and
// learning rate `lr`, writing into `scale` a per-element magnitude of the terms that were combined
// (the same rule evaluated on absolute values, so it never cancels): the float32 result can only be
// resolved to a few ulps of that magnitude.
template <class Ref>
concept Reference = requires(Ref r, std::vector<double>& p, const std::vector<float>& g, double lr,
                             std::vector<double>& scale) {
  r.step(p, g, lr, scale);
};

struct Comparison {
  double max_error = 0.0;  // max over steps and elements of relative_error()
  std::size_t step = 0, element = 0;
  float value = 0.0f;
  double reference = 0.0;
  std::size_t nonzero_checked = 0;  // elements whose reference result is not 0
};

// The tolerance of every comparison with a reference, and its floor.
//
// The optimizers store parameters and state in float32 (unit roundoff u = 6e-8) and compute each
// step in double, so a stored moment carries an error of about u times the magnitude of the terms
// that were summed into it. Where those terms cancel (a gradient that changes sign, momentum
// pulling against the new gradient, a parameter meeting its update), the result can be far
// smaller than that magnitude and its relative error is not bounded by anything float32 can do.
// So the error is measured relative to max(|reference|, kFloorFraction * scale), where `scale` is
// the same rule evaluated on absolute values (see Reference): where nothing cancels the floor is
// below |reference| and the check is a plain 1e-6 relative one (these are most elements, and all of
// them for the rules without momentum); where something cancels the check is an absolute bound of
// kMaxRelativeError * kFloorFraction * scale = 2.5e-7 * scale, about 2-4 ulp of the magnitudes
// that were combined. (Measured, see plugins/optim/README.md: at most 1.3e-7 * scale.)
constexpr double kMaxRelativeError = 1e-6;
constexpr double kFloorFraction = 0.25;

struct RunSetup {
  double param_amplitude = 0.0;  // parameters handed to each step: uniform in [-a, a] (0: zeros)
  std::function<double(std::size_t)> lr_at;  // learning rate of step t, set with set_learning_rate
  double floor_fraction = kFloorFraction;    // floor = floor_fraction * scale (at least 1e-30)
};

// Runs every step of `g` through the optimizer and the reference from the same parameters and
// measures the float result against the reference. Each step starts from fresh parameters (zeros,
// or random ones for the rules that read them): with zeros the float result is exactly the rounded
// update -lr * u, which a comparison after adding u to O(1) parameters could not resolve below
// ulp(parameter) / |u|; the moments still evolve over all steps.
template <Reference Ref>
Comparison compare(Optimizer& o, Ref& ref, const Sequence& g, const RunSetup& setup) {
  Comparison c;
  const std::size_t n = o.size();
  std::vector<double> pd(n), scale(n);
  for (std::size_t t = 0; t < g.size(); ++t) {
    std::vector<float> p = setup.param_amplitude > 0.0
                               ? make_params(n, setup.param_amplitude, 1000 + t)
                               : std::vector<float>(n, 0.0f);
    for (std::size_t i = 0; i < n; ++i) pd[i] = p[i];
    const double lr = setup.lr_at ? setup.lr_at(t) : o.learning_rate();
    o.set_learning_rate(lr);
    o.step(p.data(), g[t].data());
    ref.step(pd, g[t], lr, scale);
    for (std::size_t i = 0; i < n; ++i) {
      const double floor = std::max(setup.floor_fraction * scale[i], 1e-30);
      const double e = relative_error(p[i], pd[i], floor);
      if (pd[i] != 0.0) ++c.nonzero_checked;
      if (!(e <= c.max_error)) {  // also catches NaN
        c.max_error = std::isnan(e) ? HUGE_VAL : e;
        c.step = t;
        c.element = i;
        c.value = p[i];
        c.reference = pd[i];
      }
    }
  }
  return c;
}

inline std::ostream& operator<<(std::ostream& os, const Comparison& c) {
  return os << "max relative error " << c.max_error << " at step " << c.step << ", element "
            << c.element << ": " << c.value << " vs reference " << c.reference;
}

// Records the measured error as a test property (visible with --gtest_output=json:FILE).
inline void record_error(const char* key, const Comparison& c) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3e", c.max_error);
  ::testing::Test::RecordProperty(key, text);
}

// ---- contract checks that do not depend on the update rule ----

using Factory = std::function<std::unique_ptr<Optimizer>()>;

inline std::vector<std::byte> save(const Optimizer& o) {
  std::vector<std::byte> blob(o.state_bytes());
  o.save_state(blob.data());
  return blob;
}

inline bool bitwise_equal(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

// Runs steps [from, to) of `g` on `o`, starting from `p`; returns the parameters after each step.
inline Sequence run(Optimizer& o, std::vector<float>& p, const Sequence& g, std::size_t from,
                    std::size_t to) {
  Sequence out;
  for (std::size_t t = from; t < to; ++t) {
    o.step(p.data(), g[t].data());
    out.push_back(p);
  }
  return out;
}

// Save after k steps, continue; restore into a fresh optimizer, continue from the same parameters:
// both trajectories are bitwise identical, the step count travels with the state, and a restored
// blob re-saves to the same bytes.
inline void check_save_restore(const Factory& make, std::size_t k = 11) {
  const Sequence g = make_gradients();
  auto a = make();
  std::vector<float> pa = make_params(a->size(), 0.5, 7);
  run(*a, pa, g, 0, k);
  const std::vector<std::byte> blob = save(*a);
  ASSERT_EQ(blob.size(), a->state_bytes());
  const std::vector<float> p_at_k = pa;
  const Sequence cont_a = run(*a, pa, g, k, g.size());

  auto b = make();
  ASSERT_TRUE(b->load_state(blob.data(), blob.size()));
  EXPECT_EQ(b->step_count(), k);
  EXPECT_EQ(save(*b), blob);
  std::vector<float> pb = p_at_k;
  const Sequence cont_b = run(*b, pb, g, k, g.size());
  ASSERT_EQ(cont_a.size(), cont_b.size());
  for (std::size_t t = 0; t < cont_a.size(); ++t) {
    EXPECT_TRUE(bitwise_equal(cont_a[t], cont_b[t])) << "step " << k + t;
  }
  EXPECT_EQ(b->step_count(), g.size());

  // A fresh optimizer that did not load the state follows another trajectory (when there was state
  // to carry), which shows the blob carried what mattered.
  auto c = make();
  std::vector<float> pc = p_at_k;
  const Sequence cont_c = run(*c, pc, g, k, g.size());
  if (k > 0 && a->state_bytes() > kStateHeaderBytes) {
    EXPECT_FALSE(bitwise_equal(cont_a.back(), cont_c.back()));
  }
}

// load_state refuses blobs of another plugin, size, format version or variant, truncated or
// extended blobs and corrupted magic, and changes nothing when it refuses.
inline void check_load_rejects(const Factory& make,
                               const std::vector<std::vector<std::byte>>& foreign) {
  const Sequence g = make_gradients();
  auto o = make();
  std::vector<float> p = make_params(o->size(), 0.5, 3);
  run(*o, p, g, 0, 5);
  const std::vector<std::byte> before = save(*o);

  std::vector<std::vector<std::byte>> bad = foreign;
  bad.push_back({});                                                        // empty
  bad.push_back(std::vector<std::byte>(before.begin(), before.end() - 1));  // truncated
  {
    auto longer = before;
    longer.push_back(std::byte{0});
    bad.push_back(longer);
  }
  {
    auto magic = before;
    magic[0] = std::byte{'X'};
    bad.push_back(magic);
  }
  {
    auto name = before;
    name[8] = std::byte{static_cast<unsigned char>(static_cast<unsigned char>(name[8]) ^ 0x20u)};
    bad.push_back(name);
  }
  {
    auto version = before;
    version[24] =
        std::byte{static_cast<unsigned char>(static_cast<unsigned char>(version[24]) + 1)};
    bad.push_back(version);
  }
  {
    auto variant = before;
    variant[28] =
        std::byte{static_cast<unsigned char>(static_cast<unsigned char>(variant[28]) ^ 4u)};
    bad.push_back(variant);
  }
  for (std::size_t i = 0; i < bad.size(); ++i) {
    EXPECT_FALSE(o->load_state(bad[i].data(), bad[i].size())) << "blob " << i;
    EXPECT_EQ(save(*o), before) << "state changed by rejected blob " << i;
    EXPECT_EQ(o->step_count(), 5u);
  }
  EXPECT_FALSE(o->load_state(nullptr, before.size()));
  EXPECT_TRUE(o->load_state(before.data(), before.size()));
}

// reset() after some steps (and a learning-rate change, which it keeps) reproduces a fresh
// optimizer's trajectory bitwise.
inline void check_reset(const Factory& make) {
  const Sequence g = make_gradients();
  auto fresh = make();
  std::vector<float> pf = make_params(fresh->size(), 0.5, 9);
  const std::vector<float> p0 = pf;
  const Sequence ref = run(*fresh, pf, g, 0, g.size());

  auto o = make();
  std::vector<float> scratch = make_params(o->size(), 0.5, 10);
  run(*o, scratch, g, 0, 13);
  const double lr = o->learning_rate();
  o->set_learning_rate(lr * 3.0);
  o->reset();
  EXPECT_EQ(o->step_count(), 0u);
  EXPECT_EQ(o->learning_rate(), lr * 3.0);  // hyperparameters are kept
  o->set_learning_rate(lr);
  std::vector<float> p = p0;
  const Sequence again = run(*o, p, g, 0, g.size());
  for (std::size_t t = 0; t < g.size(); ++t) {
    EXPECT_TRUE(bitwise_equal(ref[t], again[t])) << "step " << t;
  }
  EXPECT_EQ(save(*o), save(*fresh));
}

// ---- the plugin module through its C entry ----

struct ExpectedParam {
  const char* name;
  std::uint32_t type;
  double default_number;
};

// dlopen()s a plugin module and keeps it mapped for the lifetime of this object.
class PluginModule {
 public:
  explicit PluginModule(const char* path) : handle_(dlopen(path, RTLD_NOW | RTLD_LOCAL)) {
    if (handle_ == nullptr) {
      error_ = dlerror();
      return;
    }
    void* sym = dlsym(handle_, ONSAC_PLUGIN_ENTRY_SYMBOL);
    if (sym == nullptr) {
      error_ = "no " ONSAC_PLUGIN_ENTRY_SYMBOL;
      return;
    }
    onsac_plugin_entry_fn entry;
    std::memcpy(&entry, &sym, sizeof entry);  // object pointer -> function pointer, POSIX style
    info_ = entry();
  }
  ~PluginModule() {
    if (handle_ != nullptr) dlclose(handle_);
  }
  PluginModule(const PluginModule&) = delete;
  PluginModule& operator=(const PluginModule&) = delete;
  const onsac_plugin_info* info() const { return info_; }
  const std::string& error() const { return error_; }

 private:
  void* handle_;
  const onsac_plugin_info* info_ = nullptr;
  std::string error_;
};

// The handshake record: ABI version, sizes, layouts and compiler identity as this test sees them,
// kind, name, and the parameter list (names, types, defaults, in this order).
inline void check_plugin_info(const onsac_plugin_info& info, const char* name,
                              const std::vector<ExpectedParam>& params) {
  EXPECT_EQ(info.abi_version, ONSAC_PLUGIN_ABI_VERSION);
  EXPECT_EQ(info.info_size, sizeof(onsac_plugin_info));
  EXPECT_EQ(info.kind, static_cast<std::uint32_t>(ONSAC_PLUGIN_OPTIMIZER));
  EXPECT_STREQ(info.name, name);
  EXPECT_STREQ(info.version, "1.0.0");
  EXPECT_STREQ(info.compiler, ONSAC_COMPILER_ID);
  ASSERT_NE(info.description, nullptr);
  EXPECT_GT(std::strlen(info.description), 0u);
  ASSERT_NE(info.capabilities, nullptr);
  const auto layouts = abi::layouts();
  for (int i = 0; i < ONSAC_LAYOUT_COUNT; ++i) {
    EXPECT_EQ(info.layouts[i].size, layouts[static_cast<std::size_t>(i)].size)
        << abi::layout_name(i);
    EXPECT_EQ(info.layouts[i].align, layouts[static_cast<std::size_t>(i)].align)
        << abi::layout_name(i);
  }
  ASSERT_EQ(info.param_count, params.size());
  for (std::size_t i = 0; i < params.size(); ++i) {
    const onsac_param_spec& s = info.params[i];
    EXPECT_STREQ(s.name, params[i].name);
    EXPECT_EQ(s.type, params[i].type) << s.name;
    EXPECT_EQ(s.default_number, params[i].default_number) << s.name;
    EXPECT_NE(s.doc, nullptr) << s.name;
  }
  EXPECT_NE(info.create, nullptr);
  EXPECT_NE(info.destroy, nullptr);
}

// Resolved values as the host would pass them: every spec's default, overridden by `set`
// (FLOAT and BOOL values given as numbers).
inline std::vector<onsac_param_value> request_values(const onsac_plugin_info& info,
                                                     const std::map<std::string, double>& set) {
  std::vector<onsac_param_value> v;
  for (std::size_t i = 0; i < info.param_count; ++i) {
    const onsac_param_spec& s = info.params[i];
    const auto it = set.find(s.name);
    const double number = it != set.end() ? it->second : s.default_number;
    v.push_back(onsac_param_value{s.name, s.type, number, static_cast<std::int64_t>(number),
                                  s.default_string});
  }
  return v;
}

// Creates an optimizer through the module's create() (nullptr and the message on failure).
struct Created {
  Optimizer* object = nullptr;
  std::string error;
};
inline Created create(const onsac_plugin_info& info, const std::vector<onsac_param_value>& values,
                      std::uint64_t count) {
  onsac_create_request r{values.data(), values.size(), count, nullptr};
  char error[256] = {};
  Created c;
  c.object = static_cast<Optimizer*>(info.create(&r, error, sizeof error));
  c.error = error;
  return c;
}

// Steps the plugin-made optimizer and `direct` (built from the same options in the test) on the
// same gradients: the trajectories are bitwise equal, so the factory passed every parameter.
inline void check_same_trajectory(Optimizer& from_plugin, Optimizer& direct) {
  ASSERT_EQ(from_plugin.size(), direct.size());
  EXPECT_EQ(from_plugin.learning_rate(), direct.learning_rate());
  const Sequence g = make_gradients(direct.size());
  std::vector<float> pa = make_params(direct.size(), 0.5, 21);
  std::vector<float> pb = pa;
  const Sequence a = run(from_plugin, pa, g, 0, g.size());
  const Sequence b = run(direct, pb, g, 0, g.size());
  for (std::size_t t = 0; t < g.size(); ++t) {
    EXPECT_TRUE(bitwise_equal(a[t], b[t])) << "step " << t;
  }
  EXPECT_EQ(save(from_plugin), save(direct));
}

}  // namespace onsac::optim::test
