fulcrum_add_test_module(net
  test_secure_channel.cpp
  test_watchdog.cpp
  test_relay.cpp)
# The relay test drives the impairing relay (sim::UdpRelay).
target_link_libraries(fulcrum_test_net PRIVATE fulcrum::sim)
