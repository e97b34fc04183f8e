fulcrum_add_test_module(skill
  test_events.cpp)
