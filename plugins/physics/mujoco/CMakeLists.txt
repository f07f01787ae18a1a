# The `mujoco` environment plugin. The glue is a static library so that tests can drive the
# MuJoCo implementation of onsac::Physics directly; the module adds only the plugin entry.
add_library(onsac_physics_mujoco_impl STATIC mujoco_physics.cpp)
add_library(onsac::physics_mujoco_impl ALIAS onsac_physics_mujoco_impl)
target_include_directories(onsac_physics_mujoco_impl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(onsac_physics_mujoco_impl
  PUBLIC onsac::sdk mujoco::mujoco
  PRIVATE onsac::warnings)
set_target_properties(onsac_physics_mujoco_impl PROPERTIES
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

onsac_add_plugin(onsac_physics_mujoco SOURCES plugin.cpp
  LIBRARIES onsac_physics_mujoco_impl onsac::warnings)
set_target_properties(onsac_physics_mujoco PROPERTIES OUTPUT_NAME "onsac_physics_mujoco")
install(TARGETS onsac_physics_mujoco LIBRARY DESTINATION ${ONSAC_PLUGIN_INSTALL_DIR})

# The raw MuJoCo loop that `onsac bench env` measures next to the env (same process, same model).
add_library(onsac_mujoco_baseline STATIC raw_baseline.cpp)
add_library(onsac::mujoco_baseline ALIAS onsac_mujoco_baseline)
target_include_directories(onsac_mujoco_baseline PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(onsac_mujoco_baseline PUBLIC mujoco::mujoco PRIVATE onsac::warnings)

if(ONSAC_BUILD_TESTS)
  add_subdirectory(test)
endif()
