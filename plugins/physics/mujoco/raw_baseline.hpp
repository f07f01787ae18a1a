// The raw MuJoCo loop that `onsac bench env` times next to the env, in the same process: the same
// model, frame skip, actions and reset states, with nothing but MuJoCo calls (no plugin boundary,
// no task code). The gap between the two is what the abstraction costs. Offered to the host as
// the plugin extension "raw_step_benchmark/1" (<onsac/extensions.h>), so the core itself never
// links MuJoCo.
#pragma once

#include <onsac/extensions.h>

#include <cstddef>

namespace onsac::mujoco {

// onsac_raw_step_benchmark_fn: loads `model` with mj_loadXML and replays the trace.
int raw_step_benchmark(const char* model, const onsac_raw_trace* trace, onsac_raw_result* result,
                       char* error, std::size_t error_capacity);

}  // namespace onsac::mujoco
