// The TOML binding of [train] (see TrainSection in trainer.hpp).
#pragma once

#include <onsac/config/checks.hpp>
#include <onsac/train/trainer.hpp>

namespace onsac::train {

template <class V>
void TrainSection::visit(V& v) {
  v("total_steps", total_steps, "environment steps of the whole run", config::at_least(1));
  v("eval_interval", eval_interval, "evaluate every this many env steps (0: never)");
  v("eval_episodes", eval_episodes, "episodes per evaluation", config::at_least(1));
  v("eval_deterministic", eval_deterministic,
    "also evaluate the deterministic (mean-action) policy");
  v("checkpoint_interval", checkpoint_interval,
    "write a checkpoint every this many env steps (0: only at the end and on a signal)");
  v("progress_interval", progress_interval,
    "seconds between progress lines when the output is not a terminal", config::positive());
  v("plot", plot, "draw learning_curve.png at the end (needs python3-matplotlib)");
}

}  // namespace onsac::train
