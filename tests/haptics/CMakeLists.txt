fulcrum_add_test_module(haptics
  test_baselines.cpp
  test_compensator.cpp
  test_contact_model.cpp
  test_force_predictor.cpp
  test_incision_force.cpp
  test_passivity.cpp)
# The force predictor is checked against the XFEM body (fem is the test's dependency, not haptics').
target_link_libraries(fulcrum_test_haptics PRIVATE fulcrum::fem)
# The compensator is tested through a simulated delay channel.
target_link_libraries(fulcrum_test_haptics PRIVATE fulcrum::sim)
