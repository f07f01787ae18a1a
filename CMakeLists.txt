cmake_minimum_required(VERSION 3.25)
project(onsac VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "ON-SAC: on-policy soft actor-critic with engine-agnostic physics plugins")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(ONSAC_NATIVE "Optimise for this machine's CPU (-march=native)" ON)
option(ONSAC_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(ONSAC_BUILD_TESTS "Build the tests" ON)
option(ONSAC_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)

include(GNUInstallDirs)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(OnsacOptions)   # onsac::warnings, sanitizers, -march
include(OnsacPlugin)    # onsac_add_plugin()
include(OnsacTesting)   # onsac_add_gtest()

# Build tree layout: executables in bin/, plugins in plugins/ (the host finds them relative to
# its own executable: <exe>/../plugins in the build tree, <exe>/../lib/onsac/plugins installed).
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/lib")
set(ONSAC_PLUGIN_OUTPUT_DIR "${CMAKE_BINARY_DIR}/plugins")
set(ONSAC_PLUGIN_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/onsac/plugins")

find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED COMPONENTS filesystem)
find_package(tomlplusplus 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(mujoco REQUIRED)
find_package(tinyxml2 REQUIRED)
if(ONSAC_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
endif()
if(ONSAC_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

add_subdirectory(core)
add_subdirectory(plugins)
if(ONSAC_BUILD_TESTS)
  add_subdirectory(tests)
endif()

# ---- the plugin SDK: headers + CMake package (find_package(onsac)) ----
include(CMakePackageConfigHelpers)
install(DIRECTORY core/include/onsac DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT sdk)
install(FILES cmake/OnsacPlugin.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/onsac COMPONENT sdk)
configure_package_config_file(cmake/onsacConfig.cmake.in
  "${CMAKE_BINARY_DIR}/onsacConfig.cmake"
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/onsac
  PATH_VARS ONSAC_PLUGIN_INSTALL_DIR)
write_basic_package_version_file("${CMAKE_BINARY_DIR}/onsacConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_BINARY_DIR}/onsacConfig.cmake" "${CMAKE_BINARY_DIR}/onsacConfigVersion.cmake"
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/onsac COMPONENT sdk)
install(EXPORT onsacTargets NAMESPACE onsac:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/onsac
  COMPONENT sdk)
