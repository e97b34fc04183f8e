# cmake -DMODE=installed|subdirectory -DSOURCE_DIR=... -DBUILD_DIR=... -DWORK_DIR=... -P run_consumer.cmake
# installed: stages `cmake --install` of BUILD_DIR into WORK_DIR/prefix and builds the consumer
#            against it with find_package (plus a pkg-config compile when pkg-config exists);
# subdirectory: builds the consumer with add_subdirectory(SOURCE_DIR).
include("${CMAKE_CURRENT_LIST_DIR}/consumer_common.cmake")

file(REMOVE_RECURSE "${WORK_DIR}")
set(consumer_src "${SOURCE_DIR}/tests/consumer")

if(MODE STREQUAL "installed")
  run("${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${WORK_DIR}/prefix")
  run("${CMAKE_COMMAND}" -S "${consumer_src}" -B "${WORK_DIR}/build" -G "${GENERATOR}" ${launcher}
      -DFULCRUM_CONSUMER_MODE=installed "-DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix")
  find_program(PKG_CONFIG pkg-config)
  if(PKG_CONFIG)
    set(ENV{PKG_CONFIG_PATH} "${WORK_DIR}/prefix/share/pkgconfig")
    execute_process(COMMAND "${PKG_CONFIG}" --cflags --libs fulcrum RESULT_VARIABLE rc
                    OUTPUT_VARIABLE flags OUTPUT_STRIP_TRAILING_WHITESPACE)
    if(NOT rc EQUAL 0)
      message(FATAL_ERROR "pkg-config cannot read the installed fulcrum.pc")
    endif()
    separate_arguments(flags UNIX_COMMAND "${flags}")
    run(c++ -std=c++20 "${consumer_src}/main.cpp" ${flags} -o "${WORK_DIR}/consumer_pkgconfig")
    run("${WORK_DIR}/consumer_pkgconfig")
  else()
    message(STATUS "pkg-config not found: fulcrum.pc not checked")
  endif()
elseif(MODE STREQUAL "subdirectory")
  run("${CMAKE_COMMAND}" -S "${consumer_src}" -B "${WORK_DIR}/build" -G "${GENERATOR}" ${launcher}
      -DFULCRUM_CONSUMER_MODE=subdirectory "-DFULCRUM_SOURCE_DIR=${SOURCE_DIR}")
else()
  message(FATAL_ERROR "MODE must be installed or subdirectory")
endif()
run("${CMAKE_COMMAND}" --build "${WORK_DIR}/build" -j 2)
run("${WORK_DIR}/build/consumer")
