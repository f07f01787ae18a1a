# onsac_add_plugin(<target> SOURCES ... [LIBRARIES ...] [OUTPUT_DIRECTORY dir] [NO_INSTALL])
#
# Builds an onsac plugin: a MODULE library with hidden visibility whose only exported symbol is
# onsac_plugin_entry (from ONSAC_PLUGIN in <onsac/plugin_sdk.hpp>). Used by the project's own plugins
# and, through find_package(onsac), by out-of-tree plugins.
function(onsac_add_plugin target)
  cmake_parse_arguments(ARG "NO_INSTALL" "OUTPUT_DIRECTORY" "SOURCES;LIBRARIES" ${ARGN})
  add_library(${target} MODULE ${ARG_SOURCES})
  if(TARGET onsac::sdk)
    target_link_libraries(${target} PRIVATE onsac::sdk)
  else()
    target_link_libraries(${target} PRIVATE onsac_sdk)
  endif()
  target_link_libraries(${target} PRIVATE ${ARG_LIBRARIES})
  set_target_properties(${target} PROPERTIES
    PREFIX ""
    CXX_VISIBILITY_PRESET hidden
    C_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON
    CXX_STANDARD 20
    CXX_STANDARD_REQUIRED ON)
  if(ARG_OUTPUT_DIRECTORY)
    set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${ARG_OUTPUT_DIRECTORY}")
  elseif(DEFINED ONSAC_PLUGIN_OUTPUT_DIR)
    set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${ONSAC_PLUGIN_OUTPUT_DIR}")
  endif()
  # Fail at link time, not at load time, on an unresolved symbol.
  target_link_options(${target} PRIVATE "LINKER:--no-undefined")
  # Installed where an installed onsac looks for plugins: <prefix>/lib/onsac/plugins.
  if(NOT ARG_NO_INSTALL)
    if(NOT DEFINED ONSAC_PLUGIN_INSTALL_DIR)
      include(GNUInstallDirs)
      set(ONSAC_PLUGIN_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/onsac/plugins")
    endif()
    install(TARGETS ${target} LIBRARY DESTINATION "${ONSAC_PLUGIN_INSTALL_DIR}" COMPONENT plugins)
  endif()
endfunction()
