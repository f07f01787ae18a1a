# onsac_add_gtest(<target> SOURCES ... [LIBRARIES ...] [LABELS ...])
# One GoogleTest executable; every TEST becomes its own ctest entry (discovered before the test run,
# so building never executes test code).
include(GoogleTest)
function(onsac_add_gtest target)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES;LABELS" ${ARGN})
  add_executable(${target} ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE ${ARG_LIBRARIES} GTest::gtest GTest::gtest_main onsac::warnings)
  # tests/support: helpers shared by the tests of every component (<onsac/test/scratch_dir.hpp>).
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  # Test executables sit beside onsac in bin/, so <exe>/../plugins finds the build tree's plugins.
  gtest_discover_tests(${target} DISCOVERY_MODE PRE_TEST
    PROPERTIES LABELS "${ARG_LABELS}" ENVIRONMENT "ONSAC_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()
