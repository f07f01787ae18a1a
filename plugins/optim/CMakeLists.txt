# Optimizer plugins. Each builds its class into a static library onsac_optim_<name>_impl that both
# the plugin module (onsac_optim_<name>, in <build>/plugins/) and its unit test link.
add_subdirectory(common)

# onsac_add_optimizer(<name>): from <name>.cpp, plugin.cpp and test/<name>_test.cpp in the calling
# directory, builds onsac_optim_<name>_impl, the plugin module onsac_optim_<name> and the test
# onsac_optim_<name>_test (which also dlopen()s the module, whose path it gets at compile time).
function(onsac_add_optimizer name)
  set(impl onsac_optim_${name}_impl)
  add_library(${impl} STATIC ${name}.cpp)
  target_include_directories(${impl} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${impl} PUBLIC onsac::sdk onsac_optim_common PRIVATE onsac::warnings)
  # sqrt without errno handling so that the elementwise loops vectorise; IEEE results unchanged.
  target_compile_options(${impl} PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-math-errno>)
  set_target_properties(${impl} PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

  onsac_add_plugin(onsac_optim_${name} SOURCES plugin.cpp LIBRARIES ${impl} onsac::warnings)

  if(ONSAC_BUILD_TESTS)
    onsac_add_gtest(onsac_optim_${name}_test SOURCES test/${name}_test.cpp
      LIBRARIES ${impl} ${CMAKE_DL_LIBS} LABELS unit)
    target_compile_definitions(onsac_optim_${name}_test PRIVATE
      ONSAC_OPTIM_PLUGIN_FILE="$<TARGET_FILE:onsac_optim_${name}>")
    add_dependencies(onsac_optim_${name}_test onsac_optim_${name})
  endif()
endfunction()

add_subdirectory(sgd)
add_subdirectory(adam)
add_subdirectory(rmsprop)

# Time of one step at the sizes of ON-SAC's networks: build/bin/onsac_optim_bench.
if(ONSAC_BUILD_BENCHMARKS)
  add_executable(onsac_optim_bench bench/optim_bench.cpp)
  target_link_libraries(onsac_optim_bench PRIVATE onsac_optim_sgd_impl onsac_optim_adam_impl
                                                  onsac_optim_rmsprop_impl benchmark::benchmark
                                                  onsac::warnings)
  target_compile_options(onsac_optim_bench PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-math-errno>)
endif()
