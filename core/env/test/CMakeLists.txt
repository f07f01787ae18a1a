# The task tests drive the MuJoCo glue directly (no plugin loading) and compare every task with an
# independent raw-MuJoCo computation; the plugin-loading tests are in plugins/physics/mujoco/test.
onsac_add_gtest(onsac_env_test
  SOURCES tasks_test.cpp bind_test.cpp
  LIBRARIES onsac::env onsac::physics_mujoco_impl mujoco::mujoco
  LABELS unit)
target_include_directories(onsac_env_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

# [env.perturbation]: scales against hand-scaled models, noise, delay, resampling, the config table.
onsac_add_gtest(onsac_env_perturbation_test
  SOURCES perturbation_test.cpp
  LIBRARIES onsac::env onsac::physics_mujoco_impl
  LABELS unit)
target_include_directories(onsac_env_perturbation_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

# read_env_config: the user's model file (xml_file) and its errors.
onsac_add_gtest(onsac_env_config_test
  SOURCES env_config_test.cpp
  LIBRARIES onsac::env
  LABELS unit)
