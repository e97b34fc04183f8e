fulcrum_add_test_module(vision
  test_camera_stereo.cpp
  test_control_law.cpp
  test_interaction.cpp
  test_online_calibration.cpp
  test_servo.cpp
  test_servo_simulation.cpp)
# The servo tests drive trajectory primitives (needle piercing) and run the closed loop in the
# simulated scene (sim::ServoScene).
target_link_libraries(fulcrum_test_vision PRIVATE fulcrum::trajectory fulcrum::sim)

# ViSP as an outside oracle (test-only dependency, through tests/support/visp_oracle.hpp).
if(TARGET fulcrum_visp_oracle)
  target_link_libraries(fulcrum_test_vision PRIVATE fulcrum_visp_oracle)
else()
  message(STATUS "ViSP not found: the ViSP oracle tests will report themselves skipped (apt-get install libvisp-dev)")
endif()
