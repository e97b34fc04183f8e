fulcrum_add_test_module(sim
  test_delay_channel.cpp
  test_teleoperation.cpp)
