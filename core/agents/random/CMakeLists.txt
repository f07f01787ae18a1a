# The uniform random policy (a baseline and the cheapest end-to-end check of the loop).
add_library(onsac_agent_random STATIC random_agent.cpp)
add_library(onsac::agent_random ALIAS onsac_agent_random)
target_include_directories(onsac_agent_random PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(onsac_agent_random PUBLIC onsac::train PRIVATE onsac::warnings)
