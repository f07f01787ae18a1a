# The `mujoco` environment plugin. The glue is a static library so that tests can drive the
# MuJoCo implementation of onsac::Physics directly; the module adds only the plugin entry.
add_library(onsac_physics_mujoco_impl STATIC mujoco_physics.cpp raw_baseline.cpp)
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

if(ONSAC_BUILD_TESTS)
  add_subdirectory(test)
endif()
