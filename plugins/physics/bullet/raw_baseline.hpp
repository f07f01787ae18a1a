// The raw Bullet loop that `onsac bench env` times next to the env, in the same process: the same
// model, frame skip, actions and reset states, driving the Bullet world directly (no
// onsac::Physics boundary, no task code). Offered as the plugin extensions "raw_step_benchmark/2"
// (with the env's own request) and "raw_step_benchmark/1" (<onsac/extensions.h>).
#pragma once

#include "bullet_world.hpp"

#include <onsac/extensions.h>

#include <cstddef>

namespace onsac::bullet {

// onsac_raw_step_benchmark_fn's body: replays the trace on a World built from `model` with
// `options` (plugin.cpp loads the model and passes the env's options).
int raw_step_benchmark_with(const mjcf::Model& model, const Options& options,
                            const onsac_raw_trace* trace, onsac_raw_result* result, char* error,
                            std::size_t error_capacity);

}  // namespace onsac::bullet
