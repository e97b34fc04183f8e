fulcrum_add_test_module(core
  test_allocation_guard.cpp
  test_assert_status.cpp
  test_fast_atan2.cpp
  test_ring_buffer.cpp
  test_rotation.cpp
  test_triple_buffer.cpp
  test_twist.cpp)
