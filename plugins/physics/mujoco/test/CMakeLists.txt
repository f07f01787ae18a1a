# Unit: the glue linked directly. Integration: the plugin loaded by the host, and the rollout and
# bench commands run as child processes.
onsac_add_gtest(onsac_physics_mujoco_test SOURCES mujoco_physics_test.cpp
  LIBRARIES onsac::physics_mujoco_impl mujoco::mujoco LABELS unit)

onsac_add_gtest(onsac_physics_mujoco_plugin_test SOURCES mujoco_plugin_test.cpp
  LIBRARIES onsac::env onsac::physics_mujoco_impl LABELS integration)
target_compile_definitions(onsac_physics_mujoco_plugin_test PRIVATE
  ONSAC_TEST_PLUGIN_DIR="$<TARGET_FILE_DIR:onsac_physics_mujoco>")
add_dependencies(onsac_physics_mujoco_plugin_test onsac_physics_mujoco)

# The rollout / bench commands in a small driver (core/cli/main.cpp registers them in `onsac`).
add_executable(onsac_env_cli cli_driver.cpp
  ${PROJECT_SOURCE_DIR}/core/cli/cmd_rollout.cpp ${PROJECT_SOURCE_DIR}/core/cli/cmd_bench_env.cpp)
target_include_directories(onsac_env_cli PRIVATE ${PROJECT_SOURCE_DIR}/core/cli)
target_link_libraries(onsac_env_cli PRIVATE onsac::env onsac::mujoco_baseline CLI11::CLI11
  nlohmann_json::nlohmann_json onsac::warnings)
add_dependencies(onsac_env_cli onsac_physics_mujoco)

onsac_add_gtest(onsac_rollout_cli_test SOURCES rollout_cli_test.cpp
  LIBRARIES onsac::env LABELS integration)
target_compile_definitions(onsac_rollout_cli_test PRIVATE
  ONSAC_TEST_CLI="$<TARGET_FILE:onsac_env_cli>"
  ONSAC_TEST_PLUGIN_DIR="$<TARGET_FILE_DIR:onsac_physics_mujoco>")
add_dependencies(onsac_rollout_cli_test onsac_env_cli)
