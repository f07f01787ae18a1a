# The `onsac` executable: one file per subcommand, registered in main.cpp.
add_executable(onsac main.cpp cmd_plugins.cpp cmd_train.cpp cmd_rollout.cpp cmd_bench_env.cpp
  cmd_bench_nn.cpp
  run_setup.cpp algorithms.cpp cmd_robustness.cpp cmd_sweep.cpp cmd_report.cpp cmd_config.cpp)
target_compile_definitions(onsac PRIVATE ONSAC_VERSION="${PROJECT_VERSION}")
target_link_libraries(onsac PRIVATE
  onsac::plugin_host onsac::common onsac::config onsac::env onsac::train
  onsac::agent_random onsac::agent_ppo onsac::agent_onsac onsac::robustness onsac::sweep
  CLI11::CLI11 nlohmann_json::nlohmann_json onsac::warnings)
install(TARGETS onsac RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Helper scripts the executable runs (the learning-curve plot): found like sims/, through
# <exe>/../share/onsac, which the build tree mirrors with a link to the source scripts/.
file(MAKE_DIRECTORY "${CMAKE_BINARY_DIR}/share/onsac")
if(NOT EXISTS "${CMAKE_BINARY_DIR}/share/onsac/scripts")
  file(CREATE_LINK "${PROJECT_SOURCE_DIR}/scripts" "${CMAKE_BINARY_DIR}/share/onsac/scripts"
    SYMBOLIC COPY_ON_ERROR)
endif()
install(PROGRAMS "${PROJECT_SOURCE_DIR}/scripts/plot_run.py" "${PROJECT_SOURCE_DIR}/scripts/report.py"
  DESTINATION ${CMAKE_INSTALL_DATADIR}/onsac/scripts)
install(FILES "${PROJECT_SOURCE_DIR}/scripts/scores.toml"
  DESTINATION ${CMAKE_INSTALL_DATADIR}/onsac/scripts)
