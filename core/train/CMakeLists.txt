# Training infrastructure shared by every algorithm: checkpoints, metrics, run directories.
add_library(onsac_train STATIC src/checkpoint.cpp src/metrics.cpp src/plugins.cpp src/progress.cpp
  src/trainer.cpp)
add_library(onsac::train ALIAS onsac_train)
target_include_directories(onsac_train PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(onsac_train
  PUBLIC onsac::common onsac::env onsac::config onsac::plugin_host PRIVATE onsac::warnings)

if(ONSAC_BUILD_TESTS)
  onsac_add_gtest(onsac_train_checkpoint_test SOURCES test/checkpoint_test.cpp
    LIBRARIES onsac::train LABELS unit)
  onsac_add_gtest(onsac_train_metrics_test SOURCES test/metrics_test.cpp
    LIBRARIES onsac::train nlohmann_json::nlohmann_json LABELS unit)
  onsac_add_gtest(onsac_train_progress_test SOURCES test/progress_test.cpp
    LIBRARIES onsac::train LABELS unit)
endif()
