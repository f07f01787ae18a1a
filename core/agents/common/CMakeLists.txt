# onsac::agent_common: replay buffer, action rescaling, Rng checkpointing, the piecewise optimizer;
# generic over agents.
add_library(onsac_agent_common STATIC src/replay_buffer.cpp src/action_scaler.cpp
  src/serialize.cpp src/piecewise_optimizer.cpp src/optimizer_keys.cpp)
add_library(onsac::agent_common ALIAS onsac_agent_common)
target_include_directories(onsac_agent_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(onsac_agent_common PUBLIC onsac::common onsac::train
  PRIVATE onsac::warnings)

if(ONSAC_BUILD_TESTS)
  onsac_add_gtest(onsac_agent_common_test
    SOURCES test/replay_buffer_test.cpp test/action_scaler_test.cpp test/serialize_test.cpp
            test/optimizer_keys_test.cpp
    LIBRARIES onsac::agent_common LABELS unit)
endif()
