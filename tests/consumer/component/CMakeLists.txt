# A downstream project that asks for one component of fulcrum (installed, or by add_subdirectory) while the outside packages
# the component does not need are hidden from CMake (CMAKE_DISABLE_FIND_PACKAGE_<P>, set by
# run_component.cmake): its configure must not look for them, and the TU, which includes the
# component's umbrella header, fails if a hidden library's headers came in anyway.
cmake_minimum_required(VERSION 3.21)
project(fulcrum_component_consumer LANGUAGES CXX)

set(FULCRUM_COMPONENT "core" CACHE STRING "the component (module) to use")
set(FULCRUM_ALLOWED "" CACHE STRING "outside packages the component may use, comma-separated")
set(FULCRUM_SOURCE_DIR "" CACHE PATH "set: use fulcrum by add_subdirectory instead of the installed package")
if(FULCRUM_SOURCE_DIR)
  add_subdirectory("${FULCRUM_SOURCE_DIR}" fulcrum)
else()
  find_package(fulcrum 0.1 CONFIG REQUIRED COMPONENTS ${FULCRUM_COMPONENT})
endif()

add_executable(component_consumer main.cpp)
target_link_libraries(component_consumer PRIVATE fulcrum::${FULCRUM_COMPONENT})
target_compile_definitions(component_consumer PRIVATE FULCRUM_UMBRELLA=<fulcrum/${FULCRUM_COMPONENT}.hpp>)
string(REPLACE "," ";" allowed "${FULCRUM_ALLOWED}")
foreach(p IN LISTS allowed)
  string(MAKE_C_IDENTIFIER "${p}" id)
  target_compile_definitions(component_consumer PRIVATE FULCRUM_ALLOW_${id})
endforeach()
