# A downstream project, as a user would write it. Built by run_consumer.cmake from CTest.
cmake_minimum_required(VERSION 3.21)
project(fulcrum_consumer LANGUAGES CXX)

set(FULCRUM_CONSUMER_MODE "installed" CACHE STRING "installed (find_package) or subdirectory")
if(FULCRUM_CONSUMER_MODE STREQUAL "installed")
  find_package(fulcrum 0.1 CONFIG REQUIRED)
else()
  add_subdirectory("${FULCRUM_SOURCE_DIR}" fulcrum)
endif()

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE fulcrum::fulcrum)
