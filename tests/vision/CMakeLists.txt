fulcrum_add_test_module(vision
  test_camera_stereo.cpp
  test_control_law.cpp
  test_interaction.cpp
  test_servo.cpp
  test_servo_simulation.cpp)
# The servo tests drive trajectory primitives (needle piercing) and the example's simulation.
target_link_libraries(fulcrum_test_vision PRIVATE fulcrum::trajectory)
target_include_directories(fulcrum_test_vision PRIVATE ${PROJECT_SOURCE_DIR}/examples/visual_servoing)

# ViSP as an outside oracle (test-only dependency, through tests/support/visp_oracle.hpp).
if(TARGET fulcrum_visp_oracle)
  target_link_libraries(fulcrum_test_vision PRIVATE fulcrum_visp_oracle)
else()
  message(STATUS "ViSP not found: the ViSP oracle tests will report themselves skipped (apt-get install libvisp-dev)")
endif()
