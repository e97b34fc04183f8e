find_package(benchmark REQUIRED)

# fulcrum_add_benchmark(<name> <module> <sources>...): a Google Benchmark executable with the
# allocation counter (benchmarks/support/bench_support.hpp).
function(fulcrum_add_benchmark name module)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE fulcrum::${module} fulcrum_test_support fulcrum_warnings
    benchmark::benchmark)
  target_include_directories(${name} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/support")
endfunction()

fulcrum_add_benchmark(fulcrum_bench_core core core/bench_core.cpp)

fulcrum_add_benchmark(fulcrum_bench_kinematics kinematics kinematics/bench_kinematics.cpp)
find_package(orocos_kdl QUIET)
if(orocos_kdl_FOUND)
  target_compile_definitions(fulcrum_bench_kinematics PRIVATE FULCRUM_HAVE_KDL=1)
  target_include_directories(fulcrum_bench_kinematics SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
  target_link_libraries(fulcrum_bench_kinematics PRIVATE ${orocos_kdl_LIBRARIES})
endif()

# The inverse against forward in a plain timing loop (an outside harness's view; docs/benchmarks.md).
add_executable(fulcrum_ik_ratio kinematics/ik_ratio.cpp)
target_link_libraries(fulcrum_ik_ratio PRIVATE fulcrum::kinematics fulcrum_warnings)

fulcrum_add_benchmark(fulcrum_bench_trajectory trajectory trajectory/bench_trajectory.cpp)

fulcrum_add_benchmark(fulcrum_bench_task task task/bench_task.cpp)
target_compile_definitions(fulcrum_bench_task PRIVATE FULCRUM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

find_package(VISP QUIET COMPONENTS visual_features vs)
if(VISP_FOUND)
  fulcrum_add_benchmark(fulcrum_bench_vision vision vision/bench_vision.cpp vision/bench_visp.cpp)
  # ViSP 3.5's headers do not compile as C++20: its reference lines are a C++17 TU (the later -std wins).
  set_source_files_properties(vision/bench_visp.cpp PROPERTIES COMPILE_OPTIONS "-std=c++17")
  target_include_directories(fulcrum_bench_vision SYSTEM PRIVATE ${VISP_INCLUDE_DIRS})
  target_link_libraries(fulcrum_bench_vision PRIVATE ${VISP_LIBRARIES})
else()
  fulcrum_add_benchmark(fulcrum_bench_vision vision vision/bench_vision.cpp)
  message(STATUS "ViSP not found: bench_vision runs without its ViSP reference lines")
endif()

fulcrum_add_benchmark(fulcrum_bench_fem fem fem/bench_fem.cpp)
fulcrum_add_benchmark(fulcrum_bench_haptics haptics haptics/bench_haptics.cpp)
target_link_libraries(fulcrum_bench_haptics PRIVATE fulcrum::sim)
fulcrum_add_benchmark(fulcrum_bench_net net net/bench_net.cpp)
fulcrum_add_benchmark(fulcrum_bench_io io io/bench_io.cpp)
fulcrum_add_benchmark(fulcrum_bench_skill skill skill/bench_skill.cpp)
target_compile_definitions(fulcrum_bench_skill PRIVATE FULCRUM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(fulcrum_bench_skill PRIVATE fulcrum::sim)

# The teleoperation comparison table of docs/haptics.md (a program, not a Google Benchmark).
add_executable(fulcrum_teleop_table haptics/teleop_table.cpp)
target_link_libraries(fulcrum_teleop_table PRIVATE fulcrum::sim fulcrum::fem fulcrum_warnings)
if(FULCRUM_BUILD_TESTS)
  add_test(NAME benchmark.teleop_table_smoke COMMAND fulcrum_teleop_table --seeds 1)
  set_tests_properties(benchmark.teleop_table_smoke PROPERTIES LABELS haptics TIMEOUT 600)
endif()
