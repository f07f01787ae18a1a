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
