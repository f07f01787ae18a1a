# Strict TOML configuration: TOML -> typed structs, resolved-config writer, documentation, and the
# host-side checking of plugin parameters. Host only: no TOML++ type crosses a plugin boundary.
add_library(onsac_config STATIC
  src/binding.cpp
  src/checks.cpp
  src/diagnostics.cpp
  src/document.cpp
  src/emit.cpp
  src/plugin_params.cpp
  src/run_config.cpp
  src/scalars.cpp
  src/suggest.cpp)
add_library(onsac::config ALIAS onsac_config)
target_include_directories(onsac_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(onsac_config PUBLIC cxx_std_20)
target_link_libraries(onsac_config
  PUBLIC tomlplusplus::tomlplusplus onsac::sdk
  PRIVATE onsac::warnings)

if(ONSAC_BUILD_TESTS)
  onsac_add_gtest(onsac_config_test
    SOURCES
      test/binding_test.cpp
      test/document_test.cpp
      test/plugin_params_test.cpp
      test/roundtrip_test.cpp
      test/run_config_test.cpp
      test/suggest_test.cpp
    LIBRARIES onsac::config
    LABELS unit)
endif()
