# The `onsac` executable: one file per subcommand, registered in main.cpp.
add_executable(onsac main.cpp cmd_plugins.cpp)
target_compile_definitions(onsac PRIVATE ONSAC_VERSION="${PROJECT_VERSION}")
target_link_libraries(onsac PRIVATE onsac::plugin_host onsac::common CLI11::CLI11 onsac::warnings)
install(TARGETS onsac RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
