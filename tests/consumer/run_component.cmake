# cmake -DPREFIX=... -DSOURCE_DIR=... -DWORK_DIR=... -DGENERATOR=... -DCOMPONENT=m -DALLOWED=a,b
#       -DHIDDEN=x,y -P run_component.cmake
# Configures tests/consumer/component against the installed PREFIX asking for COMPONENT only (or, with
# -DSUBDIRECTORY=ON, with fulcrum's source tree added by add_subdirectory), with every package in HIDDEN
# disabled for find_package, then builds and runs it.
include("${CMAKE_CURRENT_LIST_DIR}/consumer_common.cmake")

file(REMOVE_RECURSE "${WORK_DIR}")
string(REPLACE "," ";" HIDDEN "${HIDDEN}")
set(hide "")
foreach(p IN LISTS HIDDEN)
  list(APPEND hide "-DCMAKE_DISABLE_FIND_PACKAGE_${p}=TRUE")
endforeach()
if(SUBDIRECTORY)
  set(where "-DFULCRUM_SOURCE_DIR=${SOURCE_DIR}")
else()
  set(where "-DCMAKE_PREFIX_PATH=${PREFIX}")
endif()
run("${CMAKE_COMMAND}" -S "${SOURCE_DIR}/tests/consumer/component" -B "${WORK_DIR}" -G "${GENERATOR}" ${launcher}
    "${where}" "-DFULCRUM_COMPONENT=${COMPONENT}" "-DFULCRUM_ALLOWED=${ALLOWED}" ${hide})
run("${CMAKE_COMMAND}" --build "${WORK_DIR}")
run("${WORK_DIR}/component_consumer")
