# The plugin SDK used from outside: install it, build tests/sdk/example_plugin as a separate CMake
# project against it, and load the result into the already-built onsac via ONSAC_PLUGIN_PATH.
add_test(NAME sdk.out_of_tree_plugin
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${CMAKE_BINARY_DIR}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/out_of_tree
    -DONSAC=$<TARGET_FILE:onsac>
    -P ${CMAKE_CURRENT_SOURCE_DIR}/out_of_tree_plugin.cmake)
set_tests_properties(sdk.out_of_tree_plugin PROPERTIES LABELS integration TIMEOUT 600)
