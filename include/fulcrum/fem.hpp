/// @file
/// Umbrella header of the `fem` module: tetrahedral meshes, linear elasticity, fixed-pattern
/// assembly, cut geometry, shifted-Heaviside XFEM enrichment ([Paper] §4.1.1 eq. 19–22), sparse LDLᵀ
/// backends (CHOLMOD, Eigen), the factor-once bordered solver and the cut body with implicit dynamics.
#pragma once

#include "fulcrum/fem/assembly.hpp"
#include "fulcrum/fem/bordered_solver.hpp"
#include "fulcrum/fem/cut.hpp"
#include "fulcrum/fem/elasticity.hpp"
#include "fulcrum/fem/enrichment.hpp"
#include "fulcrum/fem/gmsh.hpp"
#include "fulcrum/fem/incision_simulation.hpp"
#include "fulcrum/fem/mesh.hpp"
#include "fulcrum/fem/sparse_ldlt.hpp"
#include "fulcrum/fem/vtu.hpp"
#include "fulcrum/fem/xfem_body.hpp"
