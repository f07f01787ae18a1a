# onsac::agent_onsac: the ON-SAC agent (agent.cpp: collection, critic, actor and temperature
# steps), its [agent] config and its factory make_onsac().
add_library(onsac_agent_onsac STATIC src/agent.cpp src/critics.cpp src/onsac.cpp
  src/update_rules.cpp)
add_library(onsac::agent_onsac ALIAS onsac_agent_onsac)
target_include_directories(onsac_agent_onsac PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(onsac_agent_onsac
  PUBLIC onsac::agent_common onsac::nn onsac::train onsac::config onsac::env onsac::sdk
  PRIVATE onsac::warnings)

if(ONSAC_BUILD_TESTS)
  add_subdirectory(test)
endif()

if(ONSAC_BUILD_BENCHMARKS)
  # Not a test: wall time of the pieces of an iteration (docs/performance.md, section ON-SAC).
  add_executable(onsac_agent_onsac_bench bench/onsac_bench.cpp)
  target_link_libraries(onsac_agent_onsac_bench PRIVATE onsac::agent_onsac
    onsac::physics_mujoco_impl onsac::warnings)
  add_dependencies(onsac_agent_onsac_bench onsac_optim_adam onsac_optim_rmsprop)
endif()
