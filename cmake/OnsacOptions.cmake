# Project-wide build options as INTERFACE targets (targets, not globals).

# -Wall -Wextra -Werror for project code only; third-party headers come in through imported
# targets, whose include directories CMake passes as -isystem.
add_library(onsac_warnings INTERFACE)
add_library(onsac::warnings ALIAS onsac_warnings)
target_compile_options(onsac_warnings INTERFACE
  $<$<COMPILE_LANG_AND_ID:CXX,GNU,Clang>:-Wall -Wextra -Werror -Wno-psabi>
  $<$<COMPILE_LANG_AND_ID:C,GNU,Clang>:-Wall -Wextra -Werror>)

if(ONSAC_NATIVE)
  add_compile_options($<$<COMPILE_LANGUAGE:CXX,C>:-march=native>)
endif()
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-O3>)
endif()

if(ONSAC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
