# Fixture plugins for the host tests, in three directories:
#   mixed/  a good plugin, a library that is not a plugin, a plugin of another ABI version, and a
#           file that is not a library at all (the case `onsac plugins` must explain);
#   bad/    plugins built for another compiler, with another interface layout, with a broken
#           parameter list;
#   shadow/ a second plugin with the good one's name (search order decides);
#   throwing/ entry functions that throw (a std::exception, an int).
set(fixture_root "${CMAKE_BINARY_DIR}/test-plugins")

onsac_add_plugin(onsac_fixture_good SOURCES fixtures/good_plugin.cpp
  OUTPUT_DIRECTORY "${fixture_root}/mixed" NO_INSTALL)
onsac_add_plugin(onsac_fixture_shadow SOURCES fixtures/good_plugin.cpp
  OUTPUT_DIRECTORY "${fixture_root}/shadow" NO_INSTALL)
add_library(onsac_fixture_not_a_plugin MODULE fixtures/not_a_plugin.cpp)
set_target_properties(onsac_fixture_not_a_plugin PROPERTIES PREFIX ""
  LIBRARY_OUTPUT_DIRECTORY "${fixture_root}/mixed")
onsac_add_plugin(onsac_fixture_abi_mismatch SOURCES fixtures/tampered_plugin.cpp
  OUTPUT_DIRECTORY "${fixture_root}/mixed" NO_INSTALL)
target_compile_definitions(onsac_fixture_abi_mismatch PRIVATE FIXTURE_TAMPER=1)
foreach(case IN ITEMS 2 3 4)
  onsac_add_plugin(onsac_fixture_tampered_${case} SOURCES fixtures/tampered_plugin.cpp
    OUTPUT_DIRECTORY "${fixture_root}/bad" NO_INSTALL)
  target_compile_definitions(onsac_fixture_tampered_${case} PRIVATE FIXTURE_TAMPER=${case})
endforeach()
foreach(case IN ITEMS 5 6)
  onsac_add_plugin(onsac_fixture_tampered_${case} SOURCES fixtures/tampered_plugin.cpp
    OUTPUT_DIRECTORY "${fixture_root}/throwing" NO_INSTALL)
  target_compile_definitions(onsac_fixture_tampered_${case} PRIVATE FIXTURE_TAMPER=${case})
endforeach()
file(MAKE_DIRECTORY "${fixture_root}/mixed")
file(WRITE "${fixture_root}/mixed/garbage.so" "this is not an ELF file\n")

foreach(t IN ITEMS onsac_fixture_good onsac_fixture_shadow onsac_fixture_not_a_plugin
        onsac_fixture_abi_mismatch onsac_fixture_tampered_2 onsac_fixture_tampered_3
        onsac_fixture_tampered_4 onsac_fixture_tampered_5 onsac_fixture_tampered_6)
  target_link_libraries(${t} PRIVATE onsac::sdk onsac::warnings)
endforeach()
add_custom_target(onsac_test_plugins DEPENDS onsac_fixture_good onsac_fixture_shadow
  onsac_fixture_not_a_plugin onsac_fixture_abi_mismatch onsac_fixture_tampered_2
  onsac_fixture_tampered_3 onsac_fixture_tampered_4 onsac_fixture_tampered_5
  onsac_fixture_tampered_6)

onsac_add_gtest(onsac_plugin_host_test SOURCES registry_test.cpp
  LIBRARIES onsac::plugin_host LABELS unit)
add_dependencies(onsac_plugin_host_test onsac_test_plugins)
target_compile_definitions(onsac_plugin_host_test PRIVATE
  ONSAC_TEST_PLUGIN_ROOT="${fixture_root}"
  ONSAC_TEST_GOOD_PLUGIN="$<TARGET_FILE:onsac_fixture_good>")
set(ONSAC_TEST_PLUGIN_ROOT "${fixture_root}" PARENT_SCOPE)
