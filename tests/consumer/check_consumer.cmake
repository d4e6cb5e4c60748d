# Installs the stamp build tree into a scratch prefix and builds + runs a separate project that
# only uses find_package(stamp CONFIG REQUIRED). Fails the test on any step failing.
file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)
function(run_step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "step failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
endfunction()
run_step(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
run_step(${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/build -DCMAKE_PREFIX_PATH=${prefix}
         -DCMAKE_BUILD_TYPE=Release)
run_step(${CMAKE_COMMAND} --build ${WORK_DIR}/build -j2)
run_step(${WORK_DIR}/build/stamp_consumer)
if(EXISTS ${WORK_DIR}/build/stamp_scene_consumer)
  run_step(${WORK_DIR}/build/stamp_scene_consumer)
endif()
message(STATUS "consumer project built and ran against ${prefix}")
