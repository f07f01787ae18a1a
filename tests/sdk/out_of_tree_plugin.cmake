# ctest script: install the SDK from the build tree into a scratch prefix, build the example plugin
# as a separate CMake project against it, then let the already-built `onsac` find it through
# ONSAC_PLUGIN_PATH and use it (`onsac plugins`, then a short `onsac train` whose [optimizer.actor] is
# the example's signsgd, checked to have stepped). Nothing in the core is rebuilt.
#   -DBUILD_DIR=<onsac build tree> -DSOURCE_DIR=<repo> -DWORK_DIR=<scratch> -DONSAC=<onsac exe>
foreach(v BUILD_DIR SOURCE_DIR WORK_DIR ONSAC)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "out_of_tree_plugin.cmake needs -D${v}=...")
  endif()
endforeach()

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "command failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(last_output "${out}${err}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE "${WORK_DIR}")
set(prefix "${WORK_DIR}/sdk")
set(plugin_build "${WORK_DIR}/build")
set(plugin_dir "${WORK_DIR}/plugins")

# Install only the SDK component: headers + CMake package, no binaries.
run(${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}" --component sdk)
if(NOT EXISTS "${prefix}/include/onsac/plugin_sdk.hpp")
  message(FATAL_ERROR "SDK install did not produce include/onsac/plugin_sdk.hpp")
endif()

run(${CMAKE_COMMAND} -S "${SOURCE_DIR}/tests/sdk/example_plugin" -B "${plugin_build}"
    -DCMAKE_BUILD_TYPE=Release "-DCMAKE_PREFIX_PATH=${prefix}")
run(${CMAKE_COMMAND} --build "${plugin_build}")
file(MAKE_DIRECTORY "${plugin_dir}")
file(COPY "${plugin_build}/example_signsgd.so" DESTINATION "${plugin_dir}")

# `onsac plugins` lists it, found through ONSAC_PLUGIN_PATH.
run(${CMAKE_COMMAND} -E env "ONSAC_PLUGIN_PATH=${plugin_dir}" "${ONSAC}" plugins)
if(NOT last_output MATCHES "optimizer +signsgd +1\\.0\\.0 +[^\n]*example_signsgd\\.so")
  message(FATAL_ERROR "onsac plugins did not list the out-of-tree plugin:\n${last_output}")
endif()
string(FIND "${last_output}" "Rejected files" rejected_at)
string(SUBSTRING "${last_output}" ${rejected_at} -1 rejected_part)
if(rejected_part MATCHES "example_signsgd\\.so")
  message(FATAL_ERROR "the out-of-tree plugin was rejected:\n${last_output}")
endif()

# ... and uses it: a short ON-SAC run whose actor is stepped by the out-of-tree optimizer.
file(WRITE "${WORK_DIR}/job.toml" "algorithm = \"onsac\"
[env]
task = \"InvertedPendulum-v5\"
[train]
total_steps = 400
eval_interval = 0
checkpoint_interval = 0
plot = false
[agent]
warmup_steps = 100
update_after = 100
critic_updates = 10
actor_hidden = [16, 16]
critic_hidden = [16, 16]
[optimizer.actor]
plugin = \"signsgd\"
learning_rate = 0.001
")
run(${CMAKE_COMMAND} -E env "ONSAC_PLUGIN_PATH=${plugin_dir}" "${ONSAC}" train
    --config "${WORK_DIR}/job.toml" --out "${WORK_DIR}/run" --force)
file(READ "${WORK_DIR}/run/config.toml" resolved)
if(NOT resolved MATCHES "\\[optimizer\\.actor\\][^[]*plugin = \"signsgd\"")
  message(FATAL_ERROR "the run did not use the out-of-tree optimizer:\n${resolved}")
endif()
if(NOT EXISTS "${WORK_DIR}/run/checkpoint.bin")
  message(FATAL_ERROR "the run wrote no checkpoint")
endif()
# ... and it stepped: the checkpoint's section onsac/optimizer/actor is the example's state, its
# step count (a section is: name length u32, name, size u64, bytes; little-endian).
file(READ "${WORK_DIR}/run/checkpoint.bin" ckpt HEX)
string(HEX "onsac/optimizer/actor" name_hex)
string(FIND "${ckpt}" "${name_hex}" at)
if(at LESS 0)
  message(FATAL_ERROR "the checkpoint has no onsac/optimizer/actor section")
endif()
string(LENGTH "${name_hex}" name_len)
math(EXPR size_at "${at} + ${name_len}")
string(SUBSTRING "${ckpt}" ${size_at} 32 size_and_steps)
string(SUBSTRING "${size_and_steps}" 0 16 size_hex)
string(SUBSTRING "${size_and_steps}" 16 16 steps_hex)
if(NOT size_hex STREQUAL "0800000000000000")
  message(FATAL_ERROR "onsac/optimizer/actor is not the example's 8-byte state: size ${size_hex}")
endif()
if(steps_hex STREQUAL "0000000000000000")
  message(FATAL_ERROR "the out-of-tree optimizer never stepped (its step count is 0)")
endif()
message(STATUS "the example optimizer's step count (little-endian hex): ${steps_hex}")
message(STATUS "out-of-tree plugin built against the installed SDK, found and used:\n${last_output}")
