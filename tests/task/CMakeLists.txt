fulcrum_add_test_module(task
  test_planner.cpp
  test_task.cpp
  test_task_file.cpp)
target_compile_definitions(fulcrum_test_task PRIVATE FULCRUM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Boost Graph's Bellman–Ford as an independent oracle (test-only, header-only).
find_package(Boost 1.70 QUIET)
if(Boost_FOUND AND EXISTS "${Boost_INCLUDE_DIRS}/boost/graph/bellman_ford_shortest_paths.hpp")
  target_compile_definitions(fulcrum_test_task PRIVATE FULCRUM_HAVE_BOOST_GRAPH=1)
  target_include_directories(fulcrum_test_task SYSTEM PRIVATE ${Boost_INCLUDE_DIRS})
else()
  message(STATUS "Boost Graph not found: the Bellman-Ford oracle test will report itself skipped (apt-get install libboost-graph-dev)")
endif()
