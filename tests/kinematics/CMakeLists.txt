fulcrum_add_test_module(kinematics
  test_arm.cpp
  test_edges.cpp
  test_instrument.cpp
  test_joint_limits.cpp
  test_opw.cpp
  test_serial_chain.cpp
  test_system_config.cpp)
target_compile_definitions(fulcrum_test_kinematics PRIVATE FULCRUM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Orocos KDL as an outside oracle (test-only dependency).
find_package(orocos_kdl QUIET)
if(orocos_kdl_FOUND)
  target_compile_definitions(fulcrum_test_kinematics PRIVATE FULCRUM_HAVE_KDL=1)
  target_include_directories(fulcrum_test_kinematics SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
  target_link_libraries(fulcrum_test_kinematics PRIVATE ${orocos_kdl_LIBRARIES})
else()
  message(STATUS "Orocos KDL not found: the KDL oracle test will report itself skipped (apt-get install liborocos-kdl-dev)")
endif()
