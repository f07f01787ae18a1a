# The `onsac` command line, exercised through the real executable.
onsac_add_gtest(onsac_cli_test SOURCES plugins_command_test.cpp LIBRARIES onsac::sdk LABELS integration)
add_dependencies(onsac_cli_test onsac onsac_test_plugins)
target_compile_definitions(onsac_cli_test PRIVATE
  ONSAC_EXE="$<TARGET_FILE:onsac>"
  ONSAC_TEST_PLUGIN_ROOT="${CMAKE_BINARY_DIR}/test-plugins")

onsac_add_gtest(onsac_train_cli_test SOURCES train_command_test.cpp
  LIBRARIES onsac::train nlohmann_json::nlohmann_json LABELS integration)
add_dependencies(onsac_train_cli_test onsac onsac_physics_mujoco onsac_optim_adam
  onsac_optim_rmsprop onsac_test_plugins)
target_compile_definitions(onsac_train_cli_test PRIVATE ONSAC_EXE="$<TARGET_FILE:onsac>"
  ONSAC_TEST_PLUGIN_ROOT="${CMAKE_BINARY_DIR}/test-plugins")

# `onsac robustness` on a small case: every engine plugin that is built (mujoco always).
onsac_add_gtest(onsac_robustness_cli_test SOURCES robustness_command_test.cpp
  LIBRARIES onsac::train LABELS integration)
add_dependencies(onsac_robustness_cli_test onsac onsac_physics_mujoco onsac_optim_adam)
foreach(engine onsac_physics_bullet onsac_physics_ode)
  if(TARGET ${engine})
    add_dependencies(onsac_robustness_cli_test ${engine})
  endif()
endforeach()
target_compile_definitions(onsac_robustness_cli_test PRIVATE ONSAC_EXE="$<TARGET_FILE:onsac>")

# `onsac bench critic` / `onsac bench actor` (issue 4 §5): output format and errors, no timings.
onsac_add_gtest(onsac_bench_cli_test SOURCES bench_command_test.cpp
  LIBRARIES nlohmann_json::nlohmann_json LABELS integration)
add_dependencies(onsac_bench_cli_test onsac onsac_physics_mujoco onsac_optim_adam onsac_optim_rmsprop)
target_compile_definitions(onsac_bench_cli_test PRIVATE ONSAC_EXE="$<TARGET_FILE:onsac>")

# `onsac config --describe` and docs/config-reference.md (its output with every plugin built).
onsac_add_gtest(onsac_config_cli_test SOURCES config_command_test.cpp LABELS integration)
add_dependencies(onsac_config_cli_test onsac)
set(_onsac_all_plugins 1)
foreach(plugin onsac_physics_mujoco onsac_physics_bullet onsac_physics_ode onsac_optim_adam
        onsac_optim_rmsprop onsac_optim_sgd)
  if(TARGET ${plugin})
    add_dependencies(onsac_config_cli_test ${plugin})
  else()
    set(_onsac_all_plugins 0)
  endif()
endforeach()
target_compile_definitions(onsac_config_cli_test PRIVATE ONSAC_EXE="$<TARGET_FILE:onsac>"
  ONSAC_ALL_PLUGINS_BUILT=${_onsac_all_plugins})
