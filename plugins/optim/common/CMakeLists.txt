# Code the three optimizer plugins share: the state blob format.
add_library(onsac_optim_common STATIC state_blob.cpp)
target_include_directories(onsac_optim_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_compile_features(onsac_optim_common PUBLIC cxx_std_20)
target_link_libraries(onsac_optim_common PRIVATE onsac::warnings)
# Linked into plugin modules: keep its symbols out of their dynamic symbol tables.
set_target_properties(onsac_optim_common PROPERTIES CXX_VISIBILITY_PRESET hidden
                                                    VISIBILITY_INLINES_HIDDEN ON)
