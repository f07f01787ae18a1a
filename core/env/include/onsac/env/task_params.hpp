// The parameters of the eleven Gymnasium MuJoCo-v5 tasks, one struct per task, with Gymnasium's
// constructor argument names and defaults (../shared/spec/gymnasium-v5-tasks.md), plus
// max_episode_steps (gym.make's TimeLimit). Each struct opts into the config reader with visit(),
// so every field is settable in the [env.task] table under the same name.
//
// xml_file: unset means the project's model sims/<kModelFile>, found in the data directory; set in
// a TOML file, it is relative to that file. The model must use Gymnasium's joint, body and site
// names.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

namespace onsac::env {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

#define ONSAC_TASK_COMMON_VISIT(v)                                          \
  v("xml_file", xml_file, "MJCF model; unset = the project's sims/ model"); \
  v("frame_skip", frame_skip, "physics substeps per env step (>= 1)");      \
  v("max_episode_steps", max_episode_steps, "time limit in env steps (truncation, >= 1)")

struct InvertedPendulumParams {
  static constexpr std::string_view kId = "InvertedPendulum-v5";
  static constexpr std::string_view kModelFile = "inverted_pendulum.xml";
  std::optional<std::string> xml_file;
  int frame_skip = 2;
  int max_episode_steps = 1000;
  double reset_noise_scale = 0.01;
  template <class V>
  void visit(V& v) {
    ONSAC_TASK_COMMON_VISIT(v);
    v("reset_noise_scale", reset_noise_scale, "half-width of the uniform noise on qpos and qvel");
  }
};

struct InvertedDoublePendulumParams {
  static constexpr std::string_view kId = "InvertedDoublePendulum-v5";
  static constexpr std::string_view kModelFile = "inverted_double_pendulum.xml";
  std::optional<std::string> xml_file;
  int frame_skip = 5;
  int max_episode_steps = 1000;
  double healthy_reward = 10.0;
  double reset_noise_scale = 0.1;
  template <class V>
  void visit(V& v) {
    ONSAC_TASK_COMMON_VISIT(v);
    v("healthy_reward", healthy_reward, "alive bonus per non-terminal step");
    v("reset_noise_scale", reset_noise_scale, "qpos noise U(-s, s), qvel noise s * N(0, 1)");
  }
};

struct ReacherParams {
  static constexpr std::string_view kId = "Reacher-v5";
  static constexpr std::string_view kModelFile = "reacher.xml";
  std::optional<std::string> xml_file;
  int frame_skip = 2;
  int max_episode_steps = 50;
  double reward_dist_weight = 1.0;
  double reward_control_weight = 1.0;
  double reset_noise_scale = 0.1;
  template <class V>
  void visit(V& v) {
    ONSAC_TASK_COMMON_VISIT(v);
    v("reward_dist_weight", reward_dist_weight, "weight of -|fingertip - target|");
    v("reward_control_weight", reward_control_weight, "weight of -sum(action^2)");
    v("reset_noise_scale", reset_noise_scale,
      "onsac extension (Gymnasium fixes 0.1): arm qpos noise U(-s, s), qvel noise "
      "U(-s/20, s/20); the goal is always drawn");
  }
};

struct PusherParams {
  static constexpr std::string_view kId = "Pusher-v5";
  static constexpr std::string_view kModelFile = "pusher.xml";
  std::optional<std::string> xml_file;
  int frame_skip = 5;
  int max_episode_steps = 100;
  double reward_near_weight = 0.5;
  double reward_dist_weight = 1.0;
  double reward_control_weight = 0.1;
  double reset_noise_scale = 0.005;
  template <class V>
  void visit(V& v) {
    ONSAC_TASK_COMMON_VISIT(v);
    v("reward_near_weight", reward_near_weight, "weight of -|object - tips_arm|");
    v("reward_dist_weight", reward_dist_weight, "weight of -|object - goal|");
    v("reward_control_weight", reward_control_weight, "weight of -sum(action^2)");
    v("reset_noise_scale", reset_noise_scale,
      "onsac extension (Gymnasium fixes 0.005): arm qvel noise U(-s, s); the object position "
      "is always drawn");
  }
};

struct SwimmerParams {
  static constexpr std::string_view kId = "Swimmer-v5";
  static constexpr std::string_view kModelFile = "swimmer.xml";
  std::optional<std::string> xml_file;
  int frame_skip = 4;
  int max_episode_steps = 1000;
  double forward_reward_weight = 1.0;
  double ctrl_cost_weight = 1e-4;
  double reset_noise_scale = 0.1;
  bool exclude_current_positions_from_observation = true;
  template <class V>
  void visit(V& v) {
    ONSAC_TASK_COMMON_VISIT(v);
    v("forward_reward_weight", forward_reward_weight, "weight of the x velocity");
    v("ctrl_cost_weight", ctrl_cost_weight, "weight of sum(action^2)");
    v("reset_noise_scale", reset_noise_scale, "half-width of the uniform noise on qpos and qvel");
    v("exclude_current_positions_from_observation", exclude_current_positions_from_observation,
      "drop the x, y slider positions from the observation");
  }
};

struct HopperParams {
  static constexpr std::string_view kId = "Hopper-v5";
  static constexpr std::string_view kModelFile = "hopper.xml";
  std::optional<std::string> xml_file;
  int frame_skip = 4;
  int max_episode_steps = 1000;
  double forward_reward_weight = 1.0;
  double ctrl_cost_weight = 1e-3;
  double healthy_reward = 1.0;
  bool terminate_when_unhealthy = true;
  std::array<double, 2> healthy_state_range = {-100.0, 100.0};
  std::array<double, 2> healthy_z_range = {0.7, kInf};
  std::array<double, 2> healthy_angle_range = {-0.2, 0.2};
  double reset_noise_scale = 5e-3;
  bool exclude_current_positions_from_observation = true;
  template <class V>
  void visit(V& v) {
    ONSAC_TASK_COMMON_VISIT(v);
    v("forward_reward_weight", forward_reward_weight, "weight of the x velocity");
    v("ctrl_cost_weight", ctrl_cost_weight, "weight of sum(action^2)");
    v("healthy_reward", healthy_reward, "reward per healthy step");
    v("terminate_when_unhealthy", terminate_when_unhealthy, "end the episode when unhealthy");
    v("healthy_state_range", healthy_state_range,
      "open range of qpos[2:] and qvel for a healthy state");
    v("healthy_z_range", healthy_z_range, "open range of the torso height");
    v("healthy_angle_range", healthy_angle_range, "open range of the torso angle");
    v("reset_noise_scale", reset_noise_scale, "half-width of the uniform noise on qpos and qvel");
    v("exclude_current_positions_from_observation", exclude_current_positions_from_observation,
      "drop the x position from the observation");
  }
};

struct Walker2dParams {
  static constexpr std::string_view kId = "Walker2d-v5";
  static constexpr std::string_view kModelFile = "walker2d.xml";
  std::optional<std::string> xml_file;
  int frame_skip = 4;
  int max_episode_steps = 1000;
  double forward_reward_weight = 1.0;
  double ctrl_cost_weight = 1e-3;
  double healthy_reward = 1.0;
  bool terminate_when_unhealthy = true;
  std::array<double, 2> healthy_z_range = {0.8, 2.0};
  std::array<double, 2> healthy_angle_range = {-1.0, 1.0};
  double reset_noise_scale = 5e-3;
  bool exclude_current_positions_from_observation = true;
  template <class V>
  void visit(V& v) {
    ONSAC_TASK_COMMON_VISIT(v);
    v("forward_reward_weight", forward_reward_weight, "weight of the x velocity");
    v("ctrl_cost_weight", ctrl_cost_weight, "weight of sum(action^2)");
    v("healthy_reward", healthy_reward, "reward per healthy step");
    v("terminate_when_unhealthy", terminate_when_unhealthy, "end the episode when unhealthy");
    v("healthy_z_range", healthy_z_range, "open range of the torso height");
    v("healthy_angle_range", healthy_angle_range, "open range of the torso angle");
    v("reset_noise_scale", reset_noise_scale, "half-width of the uniform noise on qpos and qvel");
    v("exclude_current_positions_from_observation", exclude_current_positions_from_observation,
      "drop the x position from the observation");
  }
};

struct HalfCheetahParams {
  static constexpr std::string_view kId = "HalfCheetah-v5";
  static constexpr std::string_view kModelFile = "half_cheetah.xml";
  std::optional<std::string> xml_file;
  int frame_skip = 5;
  int max_episode_steps = 1000;
  double forward_reward_weight = 1.0;
  double ctrl_cost_weight = 0.1;
  double reset_noise_scale = 0.1;
  bool exclude_current_positions_from_observation = true;
  template <class V>
  void visit(V& v) {
    ONSAC_TASK_COMMON_VISIT(v);
    v("forward_reward_weight", forward_reward_weight, "weight of the x velocity");
    v("ctrl_cost_weight", ctrl_cost_weight, "weight of sum(action^2)");
    v("reset_noise_scale", reset_noise_scale, "qpos noise U(-s, s), qvel noise s * N(0, 1)");
    v("exclude_current_positions_from_observation", exclude_current_positions_from_observation,
      "drop the x position from the observation");
  }
};

struct AntParams {
  static constexpr std::string_view kId = "Ant-v5";
  static constexpr std::string_view kModelFile = "ant.xml";
  std::optional<std::string> xml_file;
  int frame_skip = 5;
  int max_episode_steps = 1000;
  double forward_reward_weight = 1.0;
  double ctrl_cost_weight = 0.5;
  double contact_cost_weight = 5e-4;
  double healthy_reward = 1.0;
  std::string main_body = "torso";
  bool terminate_when_unhealthy = true;
  std::array<double, 2> healthy_z_range = {0.2, 1.0};
  std::array<double, 2> contact_force_range = {-1.0, 1.0};
  double reset_noise_scale = 0.1;
  bool exclude_current_positions_from_observation = true;
  bool include_cfrc_ext_in_observation = true;
  template <class V>
  void visit(V& v) {
    ONSAC_TASK_COMMON_VISIT(v);
    v("forward_reward_weight", forward_reward_weight, "weight of the x velocity");
    v("ctrl_cost_weight", ctrl_cost_weight, "weight of sum(action^2)");
    v("contact_cost_weight", contact_cost_weight, "weight of sum(clip(cfrc_ext)^2)");
    v("healthy_reward", healthy_reward, "reward per healthy step");
    v("main_body", main_body, "name of the body whose x velocity is rewarded");
    v("terminate_when_unhealthy", terminate_when_unhealthy, "end the episode when unhealthy");
    v("healthy_z_range", healthy_z_range, "closed range of the torso height");
    v("contact_force_range", contact_force_range, "clip range of cfrc_ext");
    v("reset_noise_scale", reset_noise_scale, "qpos noise U(-s, s), qvel noise s * N(0, 1)");
    v("exclude_current_positions_from_observation", exclude_current_positions_from_observation,
      "drop the x, y position from the observation");
    v("include_cfrc_ext_in_observation", include_cfrc_ext_in_observation,
      "append the clipped contact forces of every body but the world");
  }
};

#define ONSAC_HUMANOID_INCLUDE_VISIT(v)                                                       \
  v("exclude_current_positions_from_observation", exclude_current_positions_from_observation, \
    "drop the x, y position from the observation");                                           \
  v("include_cinert_in_observation", include_cinert_in_observation, "append cinert[1:]");     \
  v("include_cvel_in_observation", include_cvel_in_observation, "append cvel[1:]");           \
  v("include_qfrc_actuator_in_observation", include_qfrc_actuator_in_observation,             \
    "append the actuator forces of the non-root dofs");                                       \
  v("include_cfrc_ext_in_observation", include_cfrc_ext_in_observation, "append cfrc_ext[1:]")

struct HumanoidParams {
  static constexpr std::string_view kId = "Humanoid-v5";
  static constexpr std::string_view kModelFile = "humanoid.xml";
  std::optional<std::string> xml_file;
  int frame_skip = 5;
  int max_episode_steps = 1000;
  double forward_reward_weight = 1.25;
  double ctrl_cost_weight = 0.1;
  double contact_cost_weight = 5e-7;
  std::array<double, 2> contact_cost_range = {-kInf, 10.0};
  double healthy_reward = 5.0;
  bool terminate_when_unhealthy = true;
  std::array<double, 2> healthy_z_range = {1.0, 2.0};
  double reset_noise_scale = 1e-2;
  bool exclude_current_positions_from_observation = true;
  bool include_cinert_in_observation = true;
  bool include_cvel_in_observation = true;
  bool include_qfrc_actuator_in_observation = true;
  bool include_cfrc_ext_in_observation = true;
  template <class V>
  void visit(V& v) {
    ONSAC_TASK_COMMON_VISIT(v);
    v("forward_reward_weight", forward_reward_weight, "weight of the centre-of-mass x velocity");
    v("ctrl_cost_weight", ctrl_cost_weight, "weight of sum(ctrl^2)");
    v("contact_cost_weight", contact_cost_weight, "weight of sum(cfrc_ext^2)");
    v("contact_cost_range", contact_cost_range, "clip range of the contact cost");
    v("healthy_reward", healthy_reward, "reward per healthy step");
    v("terminate_when_unhealthy", terminate_when_unhealthy, "end the episode when unhealthy");
    v("healthy_z_range", healthy_z_range, "open range of the torso height");
    v("reset_noise_scale", reset_noise_scale, "half-width of the uniform noise on qpos and qvel");
    ONSAC_HUMANOID_INCLUDE_VISIT(v);
  }
};

struct HumanoidStandupParams {
  static constexpr std::string_view kId = "HumanoidStandup-v5";
  static constexpr std::string_view kModelFile = "humanoidstandup.xml";
  std::optional<std::string> xml_file;
  int frame_skip = 5;
  int max_episode_steps = 1000;
  double uph_cost_weight = 1.0;
  double ctrl_cost_weight = 0.1;
  double impact_cost_weight = 0.5e-6;
  std::array<double, 2> impact_cost_range = {-kInf, 10.0};
  double reset_noise_scale = 1e-2;
  bool exclude_current_positions_from_observation = true;
  bool include_cinert_in_observation = true;
  bool include_cvel_in_observation = true;
  bool include_qfrc_actuator_in_observation = true;
  bool include_cfrc_ext_in_observation = true;
  template <class V>
  void visit(V& v) {
    ONSAC_TASK_COMMON_VISIT(v);
    v("uph_cost_weight", uph_cost_weight,
      "accepted for compatibility; Gymnasium v5 never applies it");
    v("ctrl_cost_weight", ctrl_cost_weight, "weight of sum(ctrl^2)");
    v("impact_cost_weight", impact_cost_weight, "weight of sum(cfrc_ext^2)");
    v("impact_cost_range", impact_cost_range, "clip range of the impact cost");
    v("reset_noise_scale", reset_noise_scale, "half-width of the uniform noise on qpos and qvel");
    ONSAC_HUMANOID_INCLUDE_VISIT(v);
  }
};

#undef ONSAC_HUMANOID_INCLUDE_VISIT
#undef ONSAC_TASK_COMMON_VISIT

// One alternative per task; the config binds [env.task] to the alternative chosen by `env.task`.
using TaskParams =
    std::variant<InvertedPendulumParams, InvertedDoublePendulumParams, ReacherParams, PusherParams,
                 SwimmerParams, HopperParams, Walker2dParams, HalfCheetahParams, AntParams,
                 HumanoidParams, HumanoidStandupParams>;

}  // namespace onsac::env
