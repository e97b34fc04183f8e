/// @file
/// Linear isotropic elasticity on constant-strain (linear) tetrahedra: material, element stiffness,
/// consistent and lumped mass.
#pragma once

#include <cmath>
#include <string>

#include <Eigen/Core>
#include <Eigen/LU>

#include "fulcrum/core/invalid_input.hpp"

namespace fulcrum::fem {

/// 12×12 element matrix; dofs ordered (node 0: x y z, node 1: x y z, …).
using Matrix12d = Eigen::Matrix<double, 12, 12>;

/// An isotropic linear elastic material.
struct Material {
  double youngs_modulus = 3.0e3;  ///< E [Pa] (soft tissue: 1–100 kPa)
  double poisson_ratio = 0.45;    ///< ν, in (−1, 0.5)
  double density = 1.0e3;         ///< ρ [kg/m³]

  /// Lamé's first parameter λ = Eν/((1 + ν)(1 − 2ν)) [Pa].
  [[nodiscard]] double lambda() const noexcept {
    return youngs_modulus * poisson_ratio / ((1.0 + poisson_ratio) * (1.0 - 2.0 * poisson_ratio));
  }
  /// Shear modulus μ = E/(2(1 + ν)) [Pa].
  [[nodiscard]] double mu() const noexcept { return youngs_modulus / (2.0 * (1.0 + poisson_ratio)); }

  /// Throws `InvalidInput` ("material") unless E > 0, −1 < ν < 0.5 and ρ > 0, all finite.
  void validate() const {
    if (!std::isfinite(youngs_modulus) || !(youngs_modulus > 0.0)) throw InvalidInput("material", "Young's modulus must be positive");
    if (!std::isfinite(poisson_ratio) || !(poisson_ratio > -1.0 && poisson_ratio < 0.5)) {
      throw InvalidInput("material", "Poisson's ratio must lie in (-1, 0.5)");
    }
    if (!std::isfinite(density) || !(density > 0.0)) throw InvalidInput("material", "density must be positive");
  }
};

/// The gradients of the four linear shape functions of a tetrahedron (constant over it), and its
/// volume.
struct TetGeometry {
  Eigen::Matrix<double, 3, 4> grad;  ///< column i: ∇N_i [1/m]
  double volume = 0.0;               ///< V [m³] (signed)

  /// From the four vertex positions [m]. For a degenerate tetrahedron the gradients are not finite;
  /// meshes are validated before this is called.
  TetGeometry(const Eigen::Vector3d& x0, const Eigen::Vector3d& x1, const Eigen::Vector3d& x2, const Eigen::Vector3d& x3) noexcept {
    Eigen::Matrix3d Dm;
    Dm.col(0) = x1 - x0;
    Dm.col(1) = x2 - x0;
    Dm.col(2) = x3 - x0;
    volume = Dm.determinant() / 6.0;
    const Eigen::Matrix3d G = Dm.inverse();  // rows: ∇N_1, ∇N_2, ∇N_3
    grad.rightCols<3>() = G.transpose();
    grad.col(0) = -grad.rightCols<3>().rowwise().sum();
  }
};

/// Element stiffness K_e = V·Bᵀ·D·B of a constant-strain tetrahedron, in closed form per 3×3 block:
/// K_ij = V·(λ·g_i·g_jᵀ + μ·g_j·g_iᵀ + μ·(g_i·g_j)·I), g_i = ∇N_i.
/// @param geo shape gradients and volume
/// @param material E, ν
/// @param[out] K 12×12, symmetric, 6 zero eigenvalues (rigid motions)
inline void elementStiffness(const TetGeometry& geo, const Material& material, Matrix12d& K) noexcept {
  const double lam = material.lambda(), mu = material.mu(), V = std::abs(geo.volume);
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      const Eigen::Vector3d gi = geo.grad.col(i), gj = geo.grad.col(j);
      K.block<3, 3>(3 * i, 3 * j) = V * (lam * gi * gj.transpose() + mu * gj * gi.transpose() +
                                         mu * gi.dot(gj) * Eigen::Matrix3d::Identity());
    }
  }
}

/// How mass is distributed over an element's nodes.
enum class MassKind {
  kConsistent,  ///< M_ij = ρV/20·(1 + δ_ij)·I (exact for linear shape functions)
  kLumped,      ///< M_ii = ρV/4·I (row sums of the consistent matrix)
};

/// Element mass matrix.
/// @param volume element volume [m³]
/// @param density ρ [kg/m³]
/// @param kind consistent or lumped
/// @param[out] M 12×12
inline void elementMass(double volume, double density, MassKind kind, Matrix12d& M) noexcept {
  const double m = density * std::abs(volume);
  M.setZero();
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      double c = 0.0;
      if (kind == MassKind::kConsistent) {
        c = m * (i == j ? 2.0 : 1.0) / 20.0;
      } else if (i == j) {
        c = m / 4.0;
      }
      for (int k = 0; k < 3; ++k) M(3 * i + k, 3 * j + k) = c;
    }
  }
}

}  // namespace fulcrum::fem
