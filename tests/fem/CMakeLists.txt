fulcrum_add_test_module(fem
  test_cut.cpp
  test_gmsh.cpp
  test_incision_simulation.cpp
  test_mesh.cpp
  test_xfem.cpp)
