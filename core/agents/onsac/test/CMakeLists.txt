# Unit tests drive the agent on real tasks (MuJoCo glue linked directly) with optimizers from the
# build tree's plugin modules, so the modules are built first.
set(ONSAC_AGENT_TEST_PLUGINS onsac_optim_adam onsac_optim_rmsprop onsac_optim_sgd)

onsac_add_gtest(onsac_agent_onsac_test
  SOURCES update_rules_test.cpp critic_test.cpp actor_test.cpp agent_test.cpp configs_test.cpp
    piecewise_optimizer_test.cpp reference_size_test.cpp
  LIBRARIES onsac::agent_onsac onsac::physics_mujoco_impl
  LABELS unit)
target_include_directories(onsac_agent_onsac_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
add_dependencies(onsac_agent_onsac_test ${ONSAC_AGENT_TEST_PLUGINS})

onsac_add_gtest(onsac_agent_onsac_learning_test
  SOURCES learning_test.cpp
  LIBRARIES onsac::agent_onsac onsac::physics_mujoco_impl
  LABELS integration)
target_include_directories(onsac_agent_onsac_learning_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
add_dependencies(onsac_agent_onsac_learning_test ${ONSAC_AGENT_TEST_PLUGINS})

if(NOT ONSAC_SANITIZE)
  onsac_add_gtest(onsac_agent_onsac_alloc_test
    SOURCES alloc_test.cpp
    LIBRARIES onsac::agent_onsac onsac::physics_mujoco_impl
    LABELS unit)
  target_include_directories(onsac_agent_onsac_alloc_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  add_dependencies(onsac_agent_onsac_alloc_test ${ONSAC_AGENT_TEST_PLUGINS})
endif()
