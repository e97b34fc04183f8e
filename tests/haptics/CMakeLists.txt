fulcrum_add_test_module(haptics
  test_compensator.cpp
  test_delay_channel.cpp
  test_incision_force.cpp
  test_passivity.cpp)
