fulcrum_add_test_module(drivers
  test_mxt.cpp
  test_devices.cpp)
target_compile_definitions(fulcrum_test_drivers PRIVATE FULCRUM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The drivers are tested against their simulated twins.
target_link_libraries(fulcrum_test_drivers PRIVATE fulcrum::sim)
