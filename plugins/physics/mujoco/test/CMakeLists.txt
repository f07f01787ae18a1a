# Unit: the glue linked directly. Integration: the plugin loaded by the host, and the rollout and
# bench commands run as child processes.
onsac_add_gtest(onsac_physics_mujoco_test SOURCES mujoco_physics_test.cpp
  LIBRARIES onsac::physics_mujoco_impl mujoco::mujoco LABELS unit)

onsac_add_gtest(onsac_physics_mujoco_plugin_test SOURCES mujoco_plugin_test.cpp
  LIBRARIES onsac::env onsac::physics_mujoco_impl LABELS integration)
target_compile_definitions(onsac_physics_mujoco_plugin_test PRIVATE
  ONSAC_TEST_PLUGIN_DIR="$<TARGET_FILE_DIR:onsac_physics_mujoco>")
add_dependencies(onsac_physics_mujoco_plugin_test onsac_physics_mujoco)

# `onsac rollout` and `onsac bench env` through the real executable.
onsac_add_gtest(onsac_rollout_cli_test SOURCES rollout_cli_test.cpp
  LIBRARIES onsac::env LABELS integration)
target_compile_definitions(onsac_rollout_cli_test PRIVATE
  ONSAC_TEST_CLI="$<TARGET_FILE:onsac>"
  ONSAC_TEST_PLUGIN_DIR="$<TARGET_FILE_DIR:onsac_physics_mujoco>")
add_dependencies(onsac_rollout_cli_test onsac onsac_physics_mujoco)
