fulcrum_add_test_module(fem
  test_cut.cpp
  test_gmsh.cpp
  test_incision_simulation.cpp
  test_mesh.cpp
  test_xfem.cpp)

# GetFEM as an outside oracle (Debian python3-getfem, run with /usr/bin/python3, and gmsh for an
# unstructured mesh generated during the test): fulcrum_fem_case solves each case with XfemBody,
# getfem_oracle.py solves it with GetFEM and compares. The script reports itself skipped (exit 77,
# reason printed) when GetFEM, SciPy or gmsh is missing; scripts/setup.sh installs them.
add_executable(fulcrum_fem_case getfem/fem_case.cpp)
target_link_libraries(fulcrum_fem_case PRIVATE fulcrum::fem nlohmann_json::nlohmann_json fulcrum_warnings)
find_program(FULCRUM_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(FULCRUM_SYSTEM_PYTHON)
  add_test(NAME fem.getfem_oracle
    COMMAND ${FULCRUM_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/getfem/getfem_oracle.py
            --case-tool $<TARGET_FILE:fulcrum_fem_case> --work ${CMAKE_CURRENT_BINARY_DIR}/getfem_oracle
            --summary ${CMAKE_CURRENT_BINARY_DIR}/getfem_oracle/summary.json)
  set_tests_properties(fem.getfem_oracle PROPERTIES SKIP_RETURN_CODE 77 LABELS fem TIMEOUT 900)
else()
  message(STATUS "/usr/bin/python3 not found: the GetFEM oracle test is not added")
endif()
