# Unit tests of the PPO pieces (pure math) and of the agent on real tasks (MuJoCo glue linked
# directly, optimizers from the build tree's plugin modules, which are built first).
onsac_add_gtest(onsac_agent_ppo_math_test
  SOURCES running_stats_test.cpp gae_test.cpp losses_test.cpp model_test.cpp
  LIBRARIES onsac::agent_ppo LABELS unit)

onsac_add_gtest(onsac_agent_ppo_test
  SOURCES agent_test.cpp configs_test.cpp
  LIBRARIES onsac::agent_ppo onsac::physics_mujoco_impl LABELS unit)
target_include_directories(onsac_agent_ppo_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
add_dependencies(onsac_agent_ppo_test onsac_optim_adam)

# Through the real executable (SIGKILL + resume).
onsac_add_gtest(onsac_agent_ppo_cli_test
  SOURCES train_command_test.cpp
  LIBRARIES onsac::train LABELS integration)
target_include_directories(onsac_agent_ppo_cli_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/cli)
add_dependencies(onsac_agent_ppo_cli_test onsac onsac_physics_mujoco onsac_optim_adam)
target_compile_definitions(onsac_agent_ppo_cli_test PRIVATE ONSAC_EXE="$<TARGET_FILE:onsac>")
