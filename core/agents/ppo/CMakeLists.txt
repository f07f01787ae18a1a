# onsac::agent_ppo: the PPO baseline (CleanRL's ppo_continuous_action on the project's core):
# running statistics, GAE, losses, the actor-critic, the agent and its factory make_ppo().
add_library(onsac_agent_ppo STATIC src/running_stats.cpp src/gae.cpp src/losses.cpp
  src/model.cpp src/agent.cpp src/ppo.cpp)
add_library(onsac::agent_ppo ALIAS onsac_agent_ppo)
target_include_directories(onsac_agent_ppo PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(onsac_agent_ppo
  PUBLIC onsac::agent_common onsac::nn onsac::train onsac::config onsac::env onsac::sdk
  PRIVATE onsac::warnings)

if(ONSAC_BUILD_TESTS)
  add_subdirectory(test)
endif()
