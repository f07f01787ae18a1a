# The plugin host: discovery, ABI handshake, loading with Boost.DLL, object lifetime.
add_library(onsac_plugin_host STATIC src/registry.cpp)
add_library(onsac::plugin_host ALIAS onsac_plugin_host)
target_include_directories(onsac_plugin_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(onsac_plugin_host
  PUBLIC onsac::sdk
  PRIVATE onsac::config Boost::headers Boost::filesystem ${CMAKE_DL_LIBS} onsac::warnings)

if(ONSAC_BUILD_TESTS)
  add_subdirectory(test)
endif()
