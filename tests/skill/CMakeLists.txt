fulcrum_add_test_module(skill
  test_events.cpp
  test_smoothing.cpp
  test_segmenter.cpp
  test_knowledge.cpp
  test_boundary_scorer.cpp)
target_compile_definitions(fulcrum_test_skill PRIVATE FULCRUM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The pipeline is tested on synthetic demonstrations with ground truth.
target_link_libraries(fulcrum_test_skill PRIVATE fulcrum::sim)
