# The Python package `fulcrum` (pybind11, NumPy), built into ${PROJECT_BINARY_DIR}/python/fulcrum so
# that `PYTHONPATH=build/python /usr/bin/python3 -c "import fulcrum"` works from the build tree, and
# installed into the prefix's site-packages. Few translation units: the bindings add little to a build.
# fem (CHOLMOD) is bound when its module is built; every other bound module needs only Eigen and
# nlohmann-json.
pybind11_add_module(fulcrum_python MODULE src/module.cpp src/bind_kinematics.cpp src/bind_io.cpp src/bind_trajectory.cpp
                    src/bind_task.cpp src/bind_skill.cpp src/bind_skill_knowledge.cpp src/bind_vision.cpp src/bind_haptics.cpp)
set(FULCRUM_PYTHON_DIR "${PROJECT_BINARY_DIR}/python/fulcrum")
set_target_properties(fulcrum_python PROPERTIES OUTPUT_NAME _fulcrum LIBRARY_OUTPUT_DIRECTORY "${FULCRUM_PYTHON_DIR}")
# Line tables only (-g1) where the build type asks for debug information: full -g doubles the
# bindings' compile time (pybind11's templates) and a backtrace through the extension needs lines only.
target_compile_options(fulcrum_python PRIVATE $<$<CONFIG:RelWithDebInfo,Debug>:-g1>)
target_link_libraries(fulcrum_python PRIVATE fulcrum::kinematics fulcrum::io fulcrum::trajectory fulcrum::task
                      fulcrum::skill fulcrum::vision fulcrum::haptics fulcrum_warnings)
if("fem" IN_LIST FULCRUM_BUILT_MODULES)
  target_sources(fulcrum_python PRIVATE src/bind_fem.cpp)
  target_link_libraries(fulcrum_python PRIVATE fulcrum::fem)
  target_compile_definitions(fulcrum_python PRIVATE FULCRUM_PYTHON_FEM)
  set(fulcrum_python_fem_stub fem.pyi)
else()
  message(STATUS "fulcrum: the fem module is not built (no CHOLMOD): fulcrum.fem is left out of the Python package")
endif()

# The pure-Python part and the type stubs, copied next to the extension.
set(fulcrum_python_files __init__.py _fulcrum.pyi kinematics.pyi io.pyi trajectory.pyi task.pyi skill.pyi vision.pyi
    haptics.pyi ${fulcrum_python_fem_stub} py.typed)
foreach(f IN LISTS fulcrum_python_files)
  add_custom_command(OUTPUT "${FULCRUM_PYTHON_DIR}/${f}"
    COMMAND "${CMAKE_COMMAND}" -E copy "${CMAKE_CURRENT_SOURCE_DIR}/fulcrum/${f}" "${FULCRUM_PYTHON_DIR}/${f}"
    DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/fulcrum/${f}" VERBATIM)
  list(APPEND fulcrum_python_outputs "${FULCRUM_PYTHON_DIR}/${f}")
endforeach()
add_custom_target(fulcrum_python_files ALL DEPENDS ${fulcrum_python_outputs})
add_dependencies(fulcrum_python fulcrum_python_files)

if(FULCRUM_INSTALL)
  set(FULCRUM_PYTHON_INSTALL_DIR
      "${CMAKE_INSTALL_LIBDIR}/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages/fulcrum"
      CACHE STRING "where the Python package is installed, relative to the prefix")
  install(TARGETS fulcrum_python LIBRARY DESTINATION "${FULCRUM_PYTHON_INSTALL_DIR}")
  list(TRANSFORM fulcrum_python_files PREPEND "${CMAKE_CURRENT_SOURCE_DIR}/fulcrum/" OUTPUT_VARIABLE installed_files)
  install(FILES ${installed_files} DESTINATION "${FULCRUM_PYTHON_INSTALL_DIR}")
endif()

if(FULCRUM_BUILD_TESTS)
  # The same calls in C++, printed exactly, for tests/python/test_same_numbers.py.
  add_executable(fulcrum_python_oracle "${PROJECT_SOURCE_DIR}/tests/python/oracle.cpp")
  target_link_libraries(fulcrum_python_oracle PRIVATE fulcrum::kinematics fulcrum_warnings)
  execute_process(COMMAND "${Python_EXECUTABLE}" -c "import pytest" RESULT_VARIABLE no_pytest OUTPUT_QUIET ERROR_QUIET)
  if(no_pytest)
    message(STATUS "fulcrum: pytest not importable by ${Python_EXECUTABLE}: python.pytest is not added (apt-get install python3-pytest)")
  else()
    add_test(NAME python.pytest
      COMMAND "${Python_EXECUTABLE}" -m pytest -q -p no:cacheprovider "${PROJECT_SOURCE_DIR}/tests/python"
      WORKING_DIRECTORY "${PROJECT_BINARY_DIR}")
    set(env "PYTHONPATH=${PROJECT_BINARY_DIR}/python" "FULCRUM_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
        "FULCRUM_BUILD_DIR=${PROJECT_BINARY_DIR}"
        "FULCRUM_PYTHON_ORACLE=$<TARGET_FILE:fulcrum_python_oracle>")
    # A sanitized build's extension needs the sanitizer runtimes loaded before the interpreter starts;
    # Python's own allocations are not leak-checked.
    if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=[^ ]*address")
      execute_process(COMMAND "${CMAKE_CXX_COMPILER}" -print-file-name=libasan.so OUTPUT_VARIABLE asan
                      OUTPUT_STRIP_TRAILING_WHITESPACE)
      execute_process(COMMAND "${CMAKE_CXX_COMPILER}" -print-file-name=libubsan.so OUTPUT_VARIABLE ubsan
                      OUTPUT_STRIP_TRAILING_WHITESPACE)
      list(APPEND env "LD_PRELOAD=${asan}:${ubsan}" "ASAN_OPTIONS=detect_leaks=0")
    endif()
    set_tests_properties(python.pytest PROPERTIES LABELS python TIMEOUT 300 ENVIRONMENT "${env}")
    add_test(NAME python.example_gantry_trocar_path
      COMMAND "${Python_EXECUTABLE}" "${PROJECT_SOURCE_DIR}/examples/python/gantry_trocar_path.py"
              --out "${PROJECT_BINARY_DIR}/python-gantry-test")
    set_tests_properties(python.example_gantry_trocar_path PROPERTIES LABELS python TIMEOUT 300 ENVIRONMENT "${env}")
    # Segmenting a JIGSAWS trial: a real one (the scorer trained on the other subjects) where the
    # recordings lie beside the checkout, else a synthetic trial in the JIGSAWS layout.
    set(jigsaws "${PROJECT_SOURCE_DIR}/../shared/data/jigsaws/Knot_Tying")
    set(segment_script "${PROJECT_SOURCE_DIR}/examples/python/segment_jigsaws.py")
    if(EXISTS "${jigsaws}/transcriptions")
      add_test(NAME python.example_segment_jigsaws
        COMMAND "${Python_EXECUTABLE}" "${segment_script}" --jigsaws "${jigsaws}" --trial Knot_Tying_B001
                --out "${PROJECT_BINARY_DIR}/python-segment-test")
      set_tests_properties(python.example_segment_jigsaws PROPERTIES LABELS python TIMEOUT 300 ENVIRONMENT "${env}")
    elseif(TARGET fulcrum-segment)
      message(STATUS "fulcrum: ${jigsaws} not found: python.example_segment_jigsaws runs on a synthetic trial")
      set(synthetic "${PROJECT_BINARY_DIR}/python-segment-synthetic")
      add_test(NAME python.segment_synthetic_trial COMMAND fulcrum-segment --write-synthetic "${synthetic}")
      add_test(NAME python.example_segment_jigsaws
        COMMAND "${Python_EXECUTABLE}" "${segment_script}" "${synthetic}/Synthetic_S001.txt"
                "${synthetic}/Synthetic_S001.transcription.txt" --out "${PROJECT_BINARY_DIR}/python-segment-test")
      set_tests_properties(python.segment_synthetic_trial PROPERTIES FIXTURES_SETUP python_synthetic LABELS python)
      set_tests_properties(python.example_segment_jigsaws PROPERTIES FIXTURES_REQUIRED python_synthetic LABELS python
                           TIMEOUT 300 ENVIRONMENT "${env}")
    else()
      message(STATUS "fulcrum: neither ${jigsaws} nor the examples: python.example_segment_jigsaws is not added")
    endif()
  endif()
endif()
