fulcrum_add_test_module(net
  test_secure_channel.cpp
  test_watchdog.cpp
  test_relay.cpp)
