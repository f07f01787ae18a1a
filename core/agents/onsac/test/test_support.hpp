// Shared pieces of the ON-SAC tests: environments, the plugin registry of the build tree, agents
// built through make_onsac() from TOML text, and an independent double-precision evaluation of
// the networks (written from the documented parameter layout, not with the nn library).
#pragma once

#include "mujoco_physics.hpp"

#include <onsac/agents/onsac/agent.hpp>
#include <onsac/agents/onsac/onsac.hpp>
#include <onsac/config/binding.hpp>
#include <onsac/config/document.hpp>
#include <onsac/config/plugin_params.hpp>
#include <onsac/env/env.hpp>
#include <onsac/env/resources.hpp>
#include <onsac/plugin_host/registry.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

namespace onsac::agents::test {

inline std::unique_ptr<env::Env> make_env(const env::TaskParams& p, std::uint64_t seed = 0) {
  const std::string xml = env::model_path(p, ".").string();
  return std::make_unique<env::Env>(std::make_shared<mujoco::MujocoPhysics>(xml), env::make_task(p),
                                    seed);
}

inline std::unique_ptr<env::Env> make_env(const std::string& task, std::uint64_t seed = 0) {
  return make_env(env::default_task_params(task), seed);
}

inline const host::PluginRegistry& registry() {
  static const host::PluginRegistry r(host::search_path());
  return r;
}

// [agent] and [optimizer.<role>] of a TOML text.
struct Sections {
  config::RawTable agent;
  std::map<std::string, config::PluginSection> optimizer;
  template <class V>
  void visit(V& v) {
    v("agent", agent, "");
    v("optimizer", optimizer, "");
  }
};

inline train::AlgorithmContext context(const std::string& toml, const std::string& task,
                                       std::uint64_t seed) {
  const config::Document doc = config::Document::parse(toml, "test.toml");
  Sections s = config::read<Sections>(doc);
  train::AlgorithmContext ctx;
  ctx.agent = s.agent;
  ctx.optimizers = s.optimizer;
  ctx.plugins = const_cast<host::PluginRegistry*>(&registry());
  ctx.seed = seed;
  ctx.total_steps = 1'000'000;
  ctx.make_env = [task] { return make_env(task); };
  return ctx;
}

inline std::unique_ptr<OnsacAgent> make_agent(const std::string& toml, const std::string& task,
                                              std::uint64_t seed = 1) {
  train::AlgorithmContext ctx = context(toml, task, seed);
  std::unique_ptr<train::Algorithm> a = make_onsac(ctx);
  auto* p = dynamic_cast<OnsacAgent*>(a.get());
  if (!p) throw std::logic_error("make_onsac did not return an OnsacAgent");
  a.release();
  return std::unique_ptr<OnsacAgent>(p);
}

// A small, quick configuration (small networks, tiny warm-up) for unit tests; `extra` holds
// further [agent] lines, which replace a base line of the same key.
inline std::string small_config(const std::string& extra = "") {
  std::vector<std::string> base = {"episodes_per_iteration = 2",
                                   "critics = 3",
                                   "batch_size = 8",
                                   "critic_updates = 4",
                                   "warmup_steps = 20",
                                   "update_after = 20",
                                   "actor_samples = 3",
                                   "actor_hidden = [16, 16]",
                                   "critic_hidden = [16, 12]",
                                   "threads = 1"};
  auto key = [](const std::string& line) { return line.substr(0, line.find(' ')); };
  std::string out = "[agent]\n", rest;
  std::vector<std::string> overridden;
  for (std::size_t a = 0, b; a < extra.size(); a = b + 1) {
    b = extra.find('\n', a);
    if (b == std::string::npos) b = extra.size();
    const std::string line = extra.substr(a, b - a);
    if (line.empty()) continue;
    if (line[0] == '[') {  // a following table: everything after belongs to it
      rest = extra.substr(a);
      break;
    }
    overridden.push_back(key(line));
    out += line + "\n";
  }
  for (const auto& line : base)
    if (std::find(overridden.begin(), overridden.end(), key(line)) == overridden.end())
      out += line + "\n";
  return out + rest;
}

// ---- independent double-precision networks ----

// An MLP from its flat parameters in the documented layout: per layer W (out x in, column-major),
// b, then (hidden layers with LayerNorm) gain and bias; hidden = dense -> [LayerNorm] -> tanh.
struct RefMlp {
  std::vector<int> sizes;  // input, hidden..., output
  bool layer_norm = true;
  double eps = 1e-6;
  std::vector<double> p;

  std::vector<double> forward(const std::vector<double>& x) const {
    std::vector<double> h = x;
    std::size_t off = 0;
    const std::size_t L = sizes.size() - 1;
    for (std::size_t l = 0; l < L; ++l) {
      const int in = sizes[l], out = sizes[l + 1];
      std::vector<double> z(static_cast<std::size_t>(out));
      for (int i = 0; i < out; ++i) {
        double s = 0;
        for (int c = 0; c < in; ++c)
          s += p[off + static_cast<std::size_t>(i + c * out)] * h[static_cast<std::size_t>(c)];
        z[static_cast<std::size_t>(i)] = s;
      }
      off += static_cast<std::size_t>(in * out);
      for (int i = 0; i < out; ++i)
        z[static_cast<std::size_t>(i)] += p[off + static_cast<std::size_t>(i)];
      off += static_cast<std::size_t>(out);
      if (l + 1 < L) {
        if (layer_norm) {
          double mean = 0, var = 0;
          for (double v : z) mean += v;
          mean /= out;
          for (double v : z) var += (v - mean) * (v - mean);
          var /= out;
          for (int i = 0; i < out; ++i) {
            const auto u = static_cast<std::size_t>(i);
            z[u] = p[off + u] * (z[u] - mean) / std::sqrt(var + eps) +
                   p[off + static_cast<std::size_t>(out) + u];
          }
          off += 2 * static_cast<std::size_t>(out);
        }
        for (double& v : z) v = std::tanh(v);
      }
      h = std::move(z);
    }
    return h;
  }
};

inline std::vector<double> to_double(std::span<const float> v) { return {v.begin(), v.end()}; }

// Critic k of an agent as a RefMlp.
inline RefMlp ref_critic(const OnsacAgent& a, Critics& critics, int k) {
  const OnsacConfig& c = a.config();
  nn::Mlp<float> m(critics.spec());
  critics.get_member(k, m);
  RefMlp r;
  r.sizes.push_back(static_cast<int>(critics.spec().input_dim));
  for (int h : c.critic_hidden) r.sizes.push_back(h);
  r.sizes.push_back(1);
  r.layer_norm = c.layer_norm;
  r.eps = c.layer_norm_eps;
  r.p = to_double(m.params());
  return r;
}

inline RefMlp ref_actor(OnsacAgent& a) {
  const OnsacConfig& c = a.config();
  RefMlp r;
  r.sizes.push_back(static_cast<int>(a.actor().spec().obs_dim));
  for (int h : c.actor_hidden) r.sizes.push_back(h);
  r.sizes.push_back(2 * static_cast<int>(a.actor().spec().action_dim));
  r.layer_norm = c.layer_norm;
  r.eps = c.layer_norm_eps;
  r.p = to_double(a.actor().params());
  return r;
}

// The squashed Gaussian of spec §3 for one state and one noise vector: action and log pi.
struct RefSample {
  std::vector<double> action;
  double log_prob = 0;
};
inline RefSample ref_sample(const std::vector<double>& head, const std::vector<double>& eps,
                            double log_std_min, double log_std_max) {
  const std::size_t A = eps.size();
  RefSample s;
  for (std::size_t d = 0; d < A; ++d) {
    const double ls = std::min(std::max(head[A + d], log_std_min), log_std_max);
    const double u = head[d] + std::exp(ls) * eps[d];
    const double a = std::tanh(u);
    s.action.push_back(a);
    // log N(u; mu, sigma) - log(1 - tanh(u)^2), the latter computed directly in double.
    s.log_prob +=
        -0.5 * eps[d] * eps[d] - ls - 0.5 * std::log(2 * std::numbers::pi) - std::log1p(-a * a);
  }
  return s;
}

struct IndependentActorLoss {
  std::vector<double> coef;  // per state
  double loss = 0, entropy = 0;
};

// The actor loss of spec §2 for the agent's D and noise, from scratch (the coefficient of each
// state, the loss and the entropy estimate).
inline IndependentActorLoss independent_actor_loss(OnsacAgent& a, const RefMlp& pi,
                                                   const std::vector<RefMlp>& q, double alpha) {
  const OnsacConfig& cfg = a.config();
  const auto& ab = a.actor_batch();
  const auto O = static_cast<std::size_t>(a.env().observation_size());
  const auto A = static_cast<std::size_t>(a.env().action_size());
  const std::size_t S = ab.size;
  const int R = cfg.actor_samples;
  double all = 0, kept = 0;
  for (std::size_t s = 0; s < S; ++s) {
    all += ab.weight[s];
    kept += ab.weight[s] * ab.mask[s];
  }
  IndependentActorLoss r;
  for (std::size_t s = 0; s < S; ++s) {
    const double num = cfg.terminal_mask == "none" ? ab.weight[s] : ab.weight[s] * ab.mask[s];
    r.coef.push_back(num / (R * (cfg.terminal_mask == "both" ? kept : all)));
  }
  for (std::size_t s = 0; s < S; ++s) {
    std::vector<double> obs(O);
    for (std::size_t i = 0; i < O; ++i)
      obs[i] = ab.obs(static_cast<nn::Index>(i), static_cast<nn::Index>(s));
    const std::vector<double> head = pi.forward(obs);
    for (int rep = 0; rep < R; ++rep) {
      std::vector<double> eps(A);
      for (std::size_t d = 0; d < A; ++d)
        eps[d] = ab.eps(static_cast<nn::Index>(d), static_cast<nn::Index>(s) * R + rep);
      const RefSample smp = ref_sample(head, eps, cfg.log_std_min, cfg.log_std_max);
      std::vector<double> x = obs;
      x.insert(x.end(), smp.action.begin(), smp.action.end());
      double qbar = 0;
      for (const RefMlp& qk : q) qbar += qk.forward(x)[0];
      qbar /= static_cast<double>(q.size());
      r.loss += r.coef[s] * (alpha * smp.log_prob - qbar);
      r.entropy -= r.coef[s] * smp.log_prob;
    }
  }
  return r;
}

}  // namespace onsac::agents::test
