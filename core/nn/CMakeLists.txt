# onsac::nn — float32 Eigen network kernels: dense, tanh, LayerNorm, MLP, fused ensemble,
# tanh-Gaussian policy head; forward/backward without steady-state allocation.
set(ONSAC_NN_SOURCES
  src/activation.cpp
  src/dense.cpp
  src/gaussian.cpp
  src/gemm.cpp
  src/init.cpp
  src/layer_norm.cpp
  src/network.cpp
  src/thread_pool.cpp)

add_library(onsac_nn STATIC ${ONSAC_NN_SOURCES})
add_library(onsac::nn ALIAS onsac_nn)
target_include_directories(onsac_nn PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(onsac_nn PUBLIC cxx_std_20)
target_link_libraries(onsac_nn PUBLIC Eigen3::Eigen onsac::common Threads::Threads
                               PRIVATE onsac::warnings)
# No implicit a*b+c contraction: the kernels' FMAs are explicit, and element-wise code must round
# the same in its vector body and scalar tail (determinism across task partitions).
target_compile_options(onsac_nn PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)

if(ONSAC_BUILD_TESTS)
  foreach(name gemm thread_pool dense activation layer_norm init mlp ensemble gaussian policy)
    onsac_add_gtest(onsac_nn_${name}_test SOURCES test/${name}_test.cpp
      LIBRARIES onsac::nn LABELS unit)
    target_include_directories(onsac_nn_${name}_test PRIVATE test)
  endforeach()

  # The allocation test links a copy of the library compiled with Eigen's run-time malloc check
  # switched on (EIGEN_RUNTIME_NO_MALLOC with assertions enabled, also in Release), so that every
  # translation unit of that executable agrees on the check. The production library is unchanged.
  add_library(onsac_nn_malloc_checked STATIC EXCLUDE_FROM_ALL ${ONSAC_NN_SOURCES})
  target_include_directories(onsac_nn_malloc_checked PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_compile_features(onsac_nn_malloc_checked PUBLIC cxx_std_20)
  target_compile_definitions(onsac_nn_malloc_checked PUBLIC EIGEN_RUNTIME_NO_MALLOC)
  target_compile_options(onsac_nn_malloc_checked PUBLIC -UNDEBUG
                         PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)
  target_link_libraries(onsac_nn_malloc_checked PUBLIC Eigen3::Eigen onsac::common Threads::Threads
                                                PRIVATE onsac::warnings)
  onsac_add_gtest(onsac_nn_steady_state_test SOURCES test/steady_state_test.cpp
    LIBRARIES onsac_nn_malloc_checked LABELS unit)
  target_include_directories(onsac_nn_steady_state_test PRIVATE test)
endif()

if(ONSAC_BUILD_BENCHMARKS)
  add_executable(onsac_nn_bench bench/nn_bench.cpp)
  target_link_libraries(onsac_nn_bench PRIVATE onsac::nn benchmark::benchmark onsac::warnings)
  # OpenMP only for the comparison with Eigen's multi-threaded product (BM_GemmEigen); the library
  # itself uses its own thread pool.
  find_package(OpenMP COMPONENTS CXX)
  if(OpenMP_CXX_FOUND)
    target_link_libraries(onsac_nn_bench PRIVATE OpenMP::OpenMP_CXX)
  endif()
endif()
