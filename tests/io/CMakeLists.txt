fulcrum_add_test_module(io
  test_demonstration.cpp
  test_json.cpp)
