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

# ViSP behind plain functions, compiled as C++17 (see visp_oracle.hpp).
find_package(VISP QUIET COMPONENTS visual_features vs)
if(VISP_FOUND)
  add_library(fulcrum_visp_oracle STATIC visp_oracle.cpp)
  set_target_properties(fulcrum_visp_oracle PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
  target_include_directories(fulcrum_visp_oracle SYSTEM PRIVATE ${VISP_INCLUDE_DIRS})
  target_include_directories(fulcrum_visp_oracle PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
  target_link_libraries(fulcrum_visp_oracle PRIVATE ${VISP_LIBRARIES})
  target_compile_definitions(fulcrum_visp_oracle INTERFACE FULCRUM_HAVE_VISP=1)
endif()
