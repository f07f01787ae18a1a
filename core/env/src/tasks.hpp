// One factory per task (internal to onsac_env; the registry in registry.cpp dispatches on
// TaskParams). Each validates its parameters and throws std::invalid_argument naming the bad one.
#pragma once

#include <onsac/env/task.hpp>
#include <onsac/env/task_params.hpp>

#include <memory>

namespace onsac::env::detail {

std::unique_ptr<Task> make(const InvertedPendulumParams& p);
std::unique_ptr<Task> make(const InvertedDoublePendulumParams& p);
std::unique_ptr<Task> make(const ReacherParams& p);
std::unique_ptr<Task> make(const PusherParams& p);
std::unique_ptr<Task> make(const SwimmerParams& p);
std::unique_ptr<Task> make(const HopperParams& p);
std::unique_ptr<Task> make(const Walker2dParams& p);
std::unique_ptr<Task> make(const HalfCheetahParams& p);
std::unique_ptr<Task> make(const AntParams& p);
std::unique_ptr<Task> make(const HumanoidParams& p);
std::unique_ptr<Task> make(const HumanoidStandupParams& p);

}  // namespace onsac::env::detail
