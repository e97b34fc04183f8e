# Expects FindCHOLMOD to fail and its message to name the Debian package.
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}/empty-root")
execute_process(
  COMMAND "${CMAKE_COMMAND}" -S "${SOURCE_DIR}/tests/consumer/findcholmod_missing" -B "${WORK_DIR}/build"
          "-DFULCRUM_SOURCE_DIR=${SOURCE_DIR}" "-DCMAKE_FIND_ROOT_PATH=${WORK_DIR}/empty-root"
          -DCMAKE_FIND_ROOT_PATH_MODE_INCLUDE=ONLY -DCMAKE_FIND_ROOT_PATH_MODE_LIBRARY=ONLY
          -DCMAKE_FIND_ROOT_PATH_MODE_PACKAGE=ONLY
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0)
  message(FATAL_ERROR "configure succeeded although CHOLMOD was hidden:\n${out}")
endif()
if(NOT err MATCHES "apt-get install libsuitesparse-dev")
  message(FATAL_ERROR "FindCHOLMOD failed without naming the Debian package:\n${err}")
endif()
message(STATUS "FindCHOLMOD failed as expected:\n${err}")
