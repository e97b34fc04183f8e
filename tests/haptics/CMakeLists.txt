fulcrum_add_test_module(haptics
  test_incision_force.cpp)
