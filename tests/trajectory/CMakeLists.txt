fulcrum_add_test_module(trajectory
  test_force_restricted.cpp
  test_linear_motion.cpp
  test_planar_spline.cpp
  test_sequence.cpp
  test_time_scaling.cpp)
