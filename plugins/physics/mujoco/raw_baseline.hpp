// The raw MuJoCo loop that `onsac bench env` times next to the env, in the same process: the same
// model, frame skip, actions and reset states, with nothing but MuJoCo calls (no plugin boundary,
// no task code). The gap between the two is what the abstraction costs.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace onsac::mujoco {

struct RawTrace {
  int nu = 0;
  int frame_skip = 1;
  bool post_constraint = false;        // one mj_rnePostConstraint per env step, as the task needs
  std::vector<double> actions;         // steps * nu
  std::vector<std::int64_t> reset_at;  // env-step indices at which an episode starts
  std::vector<std::vector<double>> reset_qpos, reset_qvel;  // the state set at each of them
};

struct RawResult {
  double seconds = 0.0;        // wall time of the stepping loop
  std::int64_t env_steps = 0;  // env steps replayed
  std::vector<double> final_qpos;
};

// Loads `model` with mj_loadXML and replays the trace; throws std::runtime_error on load errors.
RawResult run_raw_baseline(const std::string& model, const RawTrace& trace);

}  // namespace onsac::mujoco
