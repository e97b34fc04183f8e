fulcrum_add_test_module(io
  test_demonstration.cpp
  test_json.cpp
  test_pose_json.cpp
  test_system_config_file.cpp)
target_compile_definitions(fulcrum_test_io PRIVATE FULCRUM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
