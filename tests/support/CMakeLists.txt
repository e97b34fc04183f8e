# Test and benchmark support: the allocation guard (an OBJECT library, so that its replacement
# operator new / malloc is linked into every executable that uses it) and the test main.
add_library(fulcrum_test_support OBJECT allocation_guard.cpp)
target_link_libraries(fulcrum_test_support PUBLIC fulcrum::core PRIVATE fulcrum_warnings)
target_include_directories(fulcrum_test_support PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
# Every TU of a test or benchmark sees Eigen's runtime allocation check (see eigen_config.hpp).
target_compile_options(fulcrum_test_support PUBLIC -include "${CMAKE_CURRENT_SOURCE_DIR}/eigen_config.hpp")

if(FULCRUM_BUILD_TESTS)
  find_package(GTest REQUIRED)
  add_library(fulcrum_test_main OBJECT test_main.cpp)
  target_link_libraries(fulcrum_test_main PUBLIC fulcrum_test_support GTest::gtest PRIVATE fulcrum_warnings)
endif()
