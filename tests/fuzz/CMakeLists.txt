# The fuzz targets' regression corpus, replayed as a plain GoogleTest (g++, no clang needed), and,
# with FULCRUM_BUILD_FUZZERS=ON and clang, the libFuzzer binary (scripts/fuzz.sh).
add_executable(fulcrum_test_fuzz_corpus test_corpus.cpp)
target_link_libraries(fulcrum_test_fuzz_corpus PRIVATE fulcrum::fulcrum fulcrum_test_support fulcrum_warnings
  fulcrum_test_main GTest::gtest)
target_compile_definitions(fulcrum_test_fuzz_corpus PRIVATE FULCRUM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(fulcrum_test_fuzz_corpus DISCOVERY_TIMEOUT 60 PROPERTIES LABELS fuzz)

if(FULCRUM_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "FULCRUM_BUILD_FUZZERS needs clang (libFuzzer): configure with CXX=clang++")
  endif()
  add_executable(fulcrum_fuzz fuzz_main.cpp)
  # libstdc++ and Eigen assertions on, ASan + UBSan made fatal.
  target_compile_definitions(fulcrum_fuzz PRIVATE _GLIBCXX_ASSERTIONS)
  target_compile_options(fulcrum_fuzz PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
    -fno-omit-frame-pointer -UNDEBUG)
  target_link_options(fulcrum_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fulcrum_fuzz PRIVATE fulcrum::fulcrum)
endif()
