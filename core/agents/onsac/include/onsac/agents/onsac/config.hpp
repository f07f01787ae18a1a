// The [agent] table of an ON-SAC run (algorithm = "onsac"): every choice of the algorithm
// (../../../../shared/spec/onsac-algorithm.md, here "the spec"), with the reference behaviour
// [ref] as the default. `onsac config --describe` prints this list with types and ranges.
#pragma once

#include <onsac/config/binding.hpp>
#include <onsac/config/checks.hpp>

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace onsac::agents {

struct OnsacConfig {
  // ---- collection (spec §2) ----
  int episodes_per_iteration = 5;
  std::uint64_t warmup_steps = 10'000;  // uniform random actions while env steps < this [ref]
  std::uint64_t update_after = 10'000;  // critic phase once env steps >= this [ref: |B| >= 1e4]
  bool actor_waits_for_warmup = true;   // actor + temperature also wait for update_after [ref]
  bool rescale_actions = true;          // tanh output -> [low, high] of the task (spec §9)

  // ---- critics (spec §2, §3) ----
  int critics = 5;
  std::uint64_t replay_size = 100'000;
  bool clear_replay_each_iteration = false;  // the "on-policy critic" ablation (spec §7)
  int critic_updates = 5000;                 // N_u per iteration [ref: fixed]
  double critic_updates_per_step = 0.0;      // > 0: N_u = round(ratio * env steps collected)
  int batch_size = 256;
  bool independent_minibatches = false;  // [ref: one minibatch shared by all critics]
  std::string critic_target = "self";    // self [ref] | min | mean over the ensemble
  bool target_network = false;           // bootstrap from Polyak-averaged copies [ref: no]
  double target_tau = 0.005;
  bool reset_critic_optimizer = true;  // re-initialise the critic optimizer every phase [ref]
  double gamma = 0.995;

  // ---- actor (spec §2) ----
  int actor_samples = 10;                   // actions per state of D [ref]
  bool discounted_actor = true;             // w = gamma^t (false: w = 1, the ablation)
  std::string terminal_mask = "numerator";  // numerator [ref quirk] | both | none

  // ---- temperature (spec §2) ----
  std::string temperature = "abs";  // abs: alpha = |x| [ref] | log: alpha = exp(x) | fixed
  double alpha_init = 1e-6;
  double alpha_min = 1e-6;
  double alpha_max = 1.0;
  std::optional<double> target_entropy;  // unset: -dim(A)

  // ---- networks (spec §3) ----
  std::vector<int> actor_hidden{256, 256};
  std::vector<int> critic_hidden{256, 256};
  bool layer_norm = true;
  double layer_norm_eps = 1e-6;
  double log_std_min = -10.0;
  double log_std_max = 2.0;
  double hidden_gain = std::sqrt(2.0);
  double actor_output_gain = 0.01;
  double critic_output_gain = std::sqrt(2.0);  // [ref: the Q head uses the tanh init too]

  // ---- execution ----
  int threads = 0;  // threads of the network kernels, caller included (0: all hardware threads)

  template <class V>
  void visit(V& v) {
    using config::at_least;
    using config::one_of;
    using config::positive;
    using config::range;
    v("episodes_per_iteration", episodes_per_iteration,
      "complete episodes collected per iteration (N_e)", at_least(1));
    v("warmup_steps", warmup_steps,
      "uniform random actions while the total env steps are below this");
    v("update_after", update_after,
      "the critic phase runs once the total env steps reach this (reference: |B| >= 10000)");
    v("actor_waits_for_warmup", actor_waits_for_warmup,
      "the actor and temperature steps also wait for update_after (false: every iteration)");
    v("rescale_actions", rescale_actions,
      "map the tanh output in [-1, 1] affinely to the task's action bounds (log pi stays in "
      "[-1, 1] space); false: hand it to the environment unchanged");
    v("critics", critics, "number of Q critics K", at_least(1));
    v("replay_size", replay_size, "capacity of the FIFO replay buffer B", at_least(1));
    v("clear_replay_each_iteration", clear_replay_each_iteration,
      "empty B at the start of every iteration (the on-policy critic ablation)");
    v("critic_updates", critic_updates,
      "critic gradient steps per iteration N_u (reference: 5000, independent of the data)",
      at_least(0));
    v("critic_updates_per_step", critic_updates_per_step,
      "when > 0: N_u = round(ratio * env steps collected in the iteration), replacing "
      "critic_updates",
      config::non_negative());
    v("batch_size", batch_size, "minibatch size of a critic step", at_least(1));
    v("independent_minibatches", independent_minibatches,
      "every critic draws its own minibatch (false: one minibatch and one next action for all)");
    v("critic_target", critic_target,
      "bootstrap value of critic i: self = Q_i(s', a') [ref], min or mean over the K critics",
      one_of({"self", "min", "mean"}));
    v("target_network", target_network,
      "bootstrap from Polyak-averaged target copies of the critics (reference: no)");
    v("target_tau", target_tau, "Polyak rate of the target networks per critic step",
      range(0.0, 1.0, config::Interval::left_open));
    v("reset_critic_optimizer", reset_critic_optimizer,
      "re-initialise the critic optimizer state at the start of every critic phase");
    v("gamma", gamma, "discount factor", range(0.0, 1.0, config::Interval::right_open));
    v("actor_samples", actor_samples, "reparameterised actions drawn per state of D", at_least(1));
    v("discounted_actor", discounted_actor,
      "weight the actor loss by gamma^t (false: uniform weights, the undiscounted ablation)");
    v("terminal_mask", terminal_mask,
      "the terminated step's state in the actor loss: numerator = masked in the numerator only "
      "[ref], both = dropped from numerator and denominator, none = kept",
      one_of({"numerator", "both", "none"}));
    v("temperature", temperature,
      "alpha parameterisation: abs = |x| clipped [ref], log = exp(x), fixed = alpha_init",
      one_of({"abs", "log", "fixed"}));
    v("alpha_init", alpha_init, "initial temperature alpha", positive());
    v("alpha_min", alpha_min, "lower clip of alpha", positive());
    v("alpha_max", alpha_max, "upper clip of alpha", positive());
    v("target_entropy", target_entropy, "entropy target H_target (unset: -dim(A))");
    v("actor_hidden", actor_hidden, "hidden layer widths of the actor", at_least(1));
    v("critic_hidden", critic_hidden, "hidden layer widths of every critic", at_least(1));
    v("layer_norm", layer_norm, "LayerNorm before every hidden tanh (actor and critics)");
    v("layer_norm_eps", layer_norm_eps, "LayerNorm variance epsilon", positive());
    v("log_std_min", log_std_min, "lower clip of the actor's log-std");
    v("log_std_max", log_std_max, "upper clip of the actor's log-std");
    v("hidden_gain", hidden_gain, "orthogonal-init gain of hidden layers", positive());
    v("actor_output_gain", actor_output_gain, "orthogonal-init gain of the policy head",
      positive());
    v("critic_output_gain", critic_output_gain,
      "orthogonal-init gain of the critic output (reference: sqrt 2, as its hidden layers)",
      positive());
    v("threads", threads, "threads of the network kernels (0: all hardware threads)", at_least(0));
  }

  void validate(config::Validator& v) const {
    if (!(alpha_min <= alpha_max)) v.error_at("alpha_min", "alpha_min is above alpha_max");
    if (temperature != "fixed" && !(alpha_min <= alpha_init && alpha_init <= alpha_max))
      v.error_at("alpha_init", "alpha_init lies outside [alpha_min, alpha_max]");
    if (!(log_std_min < log_std_max))
      v.error_at("log_std_min", "log_std_min must be below log_std_max");
    if (independent_minibatches && critic_target != "self")
      v.error_at("critic_target", "min and mean targets compare the critics on one minibatch",
                 "use critic_target = \"self\" or independent_minibatches = false");
    if (actor_hidden.empty()) v.error_at("actor_hidden", "the actor needs a hidden layer");
    if (critic_hidden.empty()) v.error_at("critic_hidden", "the critics need a hidden layer");
  }
};

}  // namespace onsac::agents
