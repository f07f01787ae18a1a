# An out-of-tree onsac plugin: a separate CMake project that knows the core only through the
# installed SDK (find_package(onsac)). tests/sdk builds it against an installed copy of the SDK
# and loads it from ONSAC_PLUGIN_PATH, with nothing in the core rebuilt.
cmake_minimum_required(VERSION 3.25)
project(onsac_example_plugin LANGUAGES CXX)

find_package(onsac 0.1 REQUIRED)

onsac_add_plugin(example_signsgd SOURCES signsgd.cpp)
target_compile_options(example_signsgd PRIVATE -Wall -Wextra -Werror)
