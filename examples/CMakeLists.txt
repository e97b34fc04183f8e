# fulcrum_add_example(<name> <modules> SOURCES <sources>...)
function(fulcrum_add_example name)
  cmake_parse_arguments(arg "" "" "MODULES;SOURCES" ${ARGN})
  add_executable(${name} ${arg_SOURCES})
  list(TRANSFORM arg_MODULES PREPEND fulcrum:: OUTPUT_VARIABLE libs)
  target_link_libraries(${name} PRIVATE ${libs} fulcrum_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/common)
endfunction()

fulcrum_add_example(fulcrum-core-tour MODULES core SOURCES core_tour/main.cpp)
if(FULCRUM_BUILD_TESTS)
  add_test(NAME example.core_tour COMMAND fulcrum-core-tour)
  set_tests_properties(example.core_tour PROPERTIES LABELS example)
endif()

fulcrum_add_example(fulcrum-gantry MODULES kinematics io SOURCES gantry/main.cpp)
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

fulcrum_add_example(fulcrum-visual-servoing MODULES vision trajectory sim SOURCES visual_servoing/main.cpp)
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

fulcrum_add_example(fulcrum-teleop MODULES net haptics sim SOURCES teleop/main.cpp)
if(FULCRUM_BUILD_TESTS)
  add_test(NAME example.teleop COMMAND fulcrum-teleop --seconds 3)
  set_tests_properties(example.teleop PROPERTIES LABELS example TIMEOUT 60)
endif()
fulcrum_add_example(fulcrum-udp-relay MODULES net sim SOURCES teleop/relay_main.cpp)
if(FULCRUM_BUILD_TESTS)
  add_test(NAME example.udp_relay COMMAND fulcrum-udp-relay --master-port 47811 --slave-port 47812 --rtt 0.05 --loss 0.01 --seconds 0.3)
  add_test(NAME example.udp_relay_options COMMAND fulcrum-udp-relay --master-port 0 --slave-port 1)
  set_tests_properties(example.udp_relay PROPERTIES LABELS example TIMEOUT 30)
  set_tests_properties(example.udp_relay_options PROPERTIES LABELS example WILL_FAIL TRUE)
endif()

fulcrum_add_example(fulcrum-segment MODULES skill io sim SOURCES knot_tying/segment_main.cpp)
target_compile_definitions(fulcrum-segment PRIVATE
  FULCRUM_SEGMENTER_MODEL="${PROJECT_SOURCE_DIR}/data/skill/jigsaws_boundary_scorer.json")
fulcrum_add_example(fulcrum-train-segmenter MODULES skill SOURCES knot_tying/train_segmenter_main.cpp)
if(FULCRUM_BUILD_TESTS)
  add_test(NAME example.segment_write COMMAND fulcrum-segment --write-synthetic ${CMAKE_CURRENT_BINARY_DIR}/segment-test)
  add_test(NAME example.segment
    COMMAND fulcrum-segment ${CMAKE_CURRENT_BINARY_DIR}/segment-test/Synthetic_S001.txt
            ${CMAKE_CURRENT_BINARY_DIR}/segment-test/Synthetic_S001.transcription.txt --events --min-f1 0.9)
  add_test(NAME example.segment_scorer
    COMMAND fulcrum-segment ${CMAKE_CURRENT_BINARY_DIR}/segment-test/Synthetic_S001.txt
            ${CMAKE_CURRENT_BINARY_DIR}/segment-test/Synthetic_S001.transcription.txt)
  add_test(NAME example.segment_malformed COMMAND fulcrum-segment ${PROJECT_SOURCE_DIR}/README.md)
  add_test(NAME example.segment_bad_number COMMAND fulcrum-segment x.txt --rate 30abc)
  set_tests_properties(example.segment_write PROPERTIES FIXTURES_SETUP segment_data LABELS example)
  set_tests_properties(example.segment example.segment_scorer PROPERTIES FIXTURES_REQUIRED segment_data LABELS example)
  set_tests_properties(example.segment_malformed example.segment_bad_number PROPERTIES WILL_FAIL TRUE LABELS example)
  # Real recordings: JIGSAWS knot tying beside the checkout (../shared/data/jigsaws), when present.
  set(FULCRUM_JIGSAWS_KNOT_TYING "${PROJECT_SOURCE_DIR}/../shared/data/jigsaws/Knot_Tying")
  if(EXISTS "${FULCRUM_JIGSAWS_KNOT_TYING}/transcriptions")
    add_test(NAME example.segment_jigsaws
      COMMAND fulcrum-segment --jigsaws ${FULCRUM_JIGSAWS_KNOT_TYING} --min-f1 0.75
              --out ${CMAKE_CURRENT_BINARY_DIR}/segment-jigsaws.json)
    add_test(NAME example.train_segmenter_reproduces
      COMMAND fulcrum-train-segmenter ${FULCRUM_JIGSAWS_KNOT_TYING} --no-loso
              --check ${PROJECT_SOURCE_DIR}/data/skill/jigsaws_boundary_scorer.json)
    # A folder with one good trial and one whose transcription overlaps: the bad one is left out.
    set(bad_dir "${CMAKE_CURRENT_BINARY_DIR}/segment-jigsaws-bad")
    file(MAKE_DIRECTORY "${bad_dir}/kinematics/AllGestures" "${bad_dir}/transcriptions")
    foreach(trial Knot_Tying_B001 Knot_Tying_B002)
      file(COPY "${FULCRUM_JIGSAWS_KNOT_TYING}/kinematics/AllGestures/${trial}.txt"
           DESTINATION "${bad_dir}/kinematics/AllGestures")
    endforeach()
    file(COPY "${FULCRUM_JIGSAWS_KNOT_TYING}/transcriptions/Knot_Tying_B001.txt" DESTINATION "${bad_dir}/transcriptions")
    file(WRITE "${bad_dir}/transcriptions/Knot_Tying_B002.txt" "1 100 G1\n100 200 G12\n")
    add_test(NAME example.segment_jigsaws_bad_trial
      COMMAND fulcrum-segment --jigsaws ${bad_dir} --out ${CMAKE_CURRENT_BINARY_DIR}/segment-jigsaws-bad.json)
    set_tests_properties(example.segment_jigsaws_bad_trial PROPERTIES PASS_REGULAR_EXPRESSION "Knot_Tying_B002 left out")
    set_tests_properties(example.segment_jigsaws example.train_segmenter_reproduces example.segment_jigsaws_bad_trial
                         PROPERTIES LABELS example)
  else()
    message(STATUS "fulcrum: ${FULCRUM_JIGSAWS_KNOT_TYING} not found: the JIGSAWS example tests are not added")
  endif()
endif()

fulcrum_add_example(fulcrum-knot-tying MODULES skill io kinematics task sim SOURCES knot_tying/knot_tying_main.cpp)
target_compile_definitions(fulcrum-knot-tying PRIVATE FULCRUM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(FULCRUM_BUILD_TESTS)
  add_test(NAME example.knot_tying COMMAND fulcrum-knot-tying --rate 30 --out ${CMAKE_CURRENT_BINARY_DIR}/knot-tying-test)
  set_tests_properties(example.knot_tying PROPERTIES LABELS example)
endif()

# The main demo: the four-arm system on simulated hardware over UDP loopback (README's first command).
fulcrum_add_example(fulcrum-demo MODULES drivers skill haptics fem net trajectory vision sim
  SOURCES system/demo_main.cpp system/demo_incision.cpp system/demo_knot_tying.cpp system/demo_vision.cpp)
target_compile_definitions(fulcrum-demo PRIVATE FULCRUM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(FULCRUM_BUILD_TESTS)
  foreach(part a b c)
    add_test(NAME example.demo_${part}
      COMMAND fulcrum-demo --part ${part} --quick --out ${CMAKE_CURRENT_BINARY_DIR}/demo-test-${part})
    set_tests_properties(example.demo_${part} PROPERTIES LABELS example TIMEOUT 300)
  endforeach()
  # Part c over 50 drawn tasks: every one completes, with no refused (branch-switching) MXT target.
  add_test(NAME example.demo_c_seeds_1_to_50
    COMMAND sh -c "mkdir -p \"$1\" && for s in $(seq 1 50); do \"$0\" --part c --quick --no-figures --seed $s --out \"$1\" > \"$1/seed_$s.log\" 2>&1 || { echo \"seed $s failed:\"; cat \"$1/seed_$s.log\"; exit 1; }; done; echo 'seeds 1-50 complete'"
      $<TARGET_FILE:fulcrum-demo> ${CMAKE_CURRENT_BINARY_DIR}/demo-test-c-seeds)
  set_tests_properties(example.demo_c_seeds_1_to_50 PROPERTIES LABELS example TIMEOUT 900)
endif()

# The PHANToM adapter (examples/drivers/phantom) needs OpenHaptics' HD API: built only where its
# headers and library are found.
include(CheckIncludeFileCXX)
check_include_file_cxx("HD/hd.h" FULCRUM_HAVE_OPENHAPTICS)
find_library(FULCRUM_OPENHAPTICS_HD HD)
if(FULCRUM_HAVE_OPENHAPTICS AND FULCRUM_OPENHAPTICS_HD)
  fulcrum_add_example(fulcrum-phantom-check MODULES drivers SOURCES drivers/phantom/phantom_check_main.cpp)
  target_link_libraries(fulcrum-phantom-check PRIVATE ${FULCRUM_OPENHAPTICS_HD})
else()
  message(STATUS "OpenHaptics (HD/hd.h, libHD) not found: the PHANToM adapter fulcrum-phantom-check is not built; "
                 "the simulated device (fulcrum/sim/haptic_device.hpp) stands in")
endif()
