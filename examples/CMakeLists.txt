# fulcrum_add_example(<name> <modules> SOURCES <sources>...)
function(fulcrum_add_example name)
  cmake_parse_arguments(arg "" "" "MODULES;SOURCES" ${ARGN})
  add_executable(${name} ${arg_SOURCES})
  list(TRANSFORM arg_MODULES PREPEND fulcrum:: OUTPUT_VARIABLE libs)
  target_link_libraries(${name} PRIVATE ${libs} fulcrum_warnings)
endfunction()

fulcrum_add_example(fulcrum-core-tour MODULES core SOURCES core_tour/main.cpp)
if(FULCRUM_BUILD_TESTS)
  add_test(NAME example.core_tour COMMAND fulcrum-core-tour)
  set_tests_properties(example.core_tour PROPERTIES LABELS example)
endif()

fulcrum_add_example(fulcrum-gantry MODULES kinematics SOURCES gantry/main.cpp)
if(FULCRUM_BUILD_TESTS)
  add_test(NAME example.gantry COMMAND fulcrum-gantry --seconds 1 --out ${CMAKE_CURRENT_BINARY_DIR}/gantry-test)
  add_test(NAME example.gantry_config
    COMMAND fulcrum-gantry --seconds 0.5 --config ${PROJECT_SOURCE_DIR}/examples/config/four_arm_gantry.json
            --out ${CMAKE_CURRENT_BINARY_DIR}/gantry-config-test)
  set_tests_properties(example.gantry example.gantry_config PROPERTIES LABELS example)
endif()

fulcrum_add_example(fulcrum-trajectory-tour MODULES trajectory SOURCES trajectory_tour/main.cpp)
if(FULCRUM_BUILD_TESTS)
  add_test(NAME example.trajectory_tour COMMAND fulcrum-trajectory-tour --out ${CMAKE_CURRENT_BINARY_DIR}/trajectory-test)
  set_tests_properties(example.trajectory_tour PROPERTIES LABELS example)
endif()

fulcrum_add_example(fulcrum-plan MODULES task SOURCES knot_tying/plan_main.cpp)
target_compile_definitions(fulcrum-plan PRIVATE FULCRUM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(FULCRUM_BUILD_TESTS)
  add_test(NAME example.plan_knot_tying COMMAND fulcrum-plan --out ${CMAKE_CURRENT_BINARY_DIR}/plan-test)
  set_tests_properties(example.plan_knot_tying PROPERTIES LABELS example)
endif()

fulcrum_add_example(fulcrum-visual-servoing MODULES vision trajectory SOURCES visual_servoing/main.cpp)
if(FULCRUM_BUILD_TESTS)
  add_test(NAME example.visual_servoing
    COMMAND fulcrum-visual-servoing --runs 20 --out ${CMAKE_CURRENT_BINARY_DIR}/visual-servoing-test)
  set_tests_properties(example.visual_servoing PROPERTIES LABELS example)
endif()

fulcrum_add_example(fulcrum-incision MODULES fem SOURCES incision/main.cpp)
if(FULCRUM_BUILD_TESTS)
  add_test(NAME example.incision COMMAND fulcrum-incision --seconds 1.5 --out ${CMAKE_CURRENT_BINARY_DIR}/incision-test)
  set_tests_properties(example.incision PROPERTIES LABELS example)
endif()
