fulcrum_add_test_module(io
  test_demonstration.cpp)
