/// @file
/// Writes a deformed, cut tetrahedral mesh as a VTK unstructured grid (`.vtu`, ASCII XML) for
/// ParaView: every cut element is split into its two pieces, each displaced by its own side's
/// enriched field, so the incision opens in the picture.
#pragma once

#include <array>
#include <fstream>
#include <ostream>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>

#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/fem/cut.hpp"
#include "fulcrum/fem/enrichment.hpp"
#include "fulcrum/fem/mesh.hpp"

namespace fulcrum::fem {

/// Writes the mesh with point data `displacement` (m) and cell data `cut` (0 uncut, 1 a piece of a
/// cut element, 2 front) and `side` (for pieces: 1 positive, 0 negative). Points are the reference
/// positions; ParaView's "Warp By Vector" on `displacement` shows the deformation.
/// @param out the stream
/// @param mesh the mesh
/// @param enrichment cut state (may be nullptr: an uncut mesh)
/// @param u standard nodal displacements (3n) [m]
/// @param a enriched dof values (m) [m] (ignored when `enrichment` is nullptr)
inline void writeVtu(std::ostream& out, const TetMesh& mesh, const Enrichment* enrichment, const Eigen::VectorXd& u,
                     const Eigen::VectorXd& a) {
  std::vector<Eigen::Vector3d> pts, disp;
  std::vector<std::array<int, 4>> cells;
  std::vector<int> cut_flag, side_flag;
  for (int i = 0; i < mesh.nodeCount(); ++i) {
    pts.push_back(mesh.nodes[static_cast<std::size_t>(i)]);
    disp.emplace_back(u.segment<3>(3 * i));
  }
  for (int e = 0; e < mesh.elementCount(); ++e) {
    const Tet& t = mesh.elements[static_cast<std::size_t>(e)];
    const ElementCut* c = enrichment != nullptr ? &enrichment->element(e) : nullptr;
    if (c == nullptr || c->kind != CutKind::kCut) {
      cells.push_back(t);
      cut_flag.push_back(c != nullptr && c->kind == CutKind::kFront ? 2 : 0);
      side_flag.push_back(0);
      continue;
    }
    std::array<Eigen::Vector3d, 4> x;
    Eigen::Vector4d phi;
    for (int k = 0; k < 4; ++k) {
      x[static_cast<std::size_t>(k)] = mesh.nodes[t[k]];
      phi(k) = enrichment->phi(t[k]);
    }
    Eigen::Matrix3d Dm;
    for (int k = 0; k < 3; ++k) Dm.col(k) = x[static_cast<std::size_t>(k) + 1] - x[0];
    const Eigen::Matrix3d Dinv = Dm.inverse();
    for (const bool positive : {true, false}) {
      for (const auto& piece : clipTetrahedra(x, phi, positive)) {
        std::array<int, 4> ids{};
        for (int k = 0; k < 4; ++k) {
          const Eigen::Vector3d& p = piece[static_cast<std::size_t>(k)];
          const Eigen::Vector3d l = Dinv * (p - x[0]);
          const Eigen::Vector4d b(1.0 - l.sum(), l.x(), l.y(), l.z());
          ids[static_cast<std::size_t>(k)] = static_cast<int>(pts.size());
          pts.push_back(p);
          disp.push_back(enrichment->displacementAt(e, b, positive, u, a));
        }
        if (signedVolume(pts[ids[0]], pts[ids[1]], pts[ids[2]], pts[ids[3]]) < 0.0) std::swap(ids[2], ids[3]);
        cells.push_back(ids);
        cut_flag.push_back(1);
        side_flag.push_back(positive ? 1 : 0);
      }
    }
  }
  out.precision(9);
  out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      << "<UnstructuredGrid>\n<Piece NumberOfPoints=\"" << pts.size() << "\" NumberOfCells=\"" << cells.size() << "\">\n"
      << "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const auto& p : pts) out << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
  out << "</DataArray>\n</Points>\n<PointData Vectors=\"displacement\">\n"
      << "<DataArray type=\"Float64\" Name=\"displacement\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const auto& d : disp) out << d.x() << ' ' << d.y() << ' ' << d.z() << '\n';
  out << "</DataArray>\n</PointData>\n<CellData Scalars=\"cut\">\n<DataArray type=\"Int32\" Name=\"cut\" format=\"ascii\">\n";
  for (int f : cut_flag) out << f << '\n';
  out << "</DataArray>\n<DataArray type=\"Int32\" Name=\"side\" format=\"ascii\">\n";
  for (int f : side_flag) out << f << '\n';
  out << "</DataArray>\n</CellData>\n<Cells>\n<DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">\n";
  for (const auto& c : cells) out << c[0] << ' ' << c[1] << ' ' << c[2] << ' ' << c[3] << '\n';
  out << "</DataArray>\n<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < cells.size(); ++k) out << 4 * (k + 1) << '\n';
  out << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < cells.size(); ++k) out << "10\n";  // VTK_TETRA
  out << "</DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
}

/// Writes a `.vtu` file (see the stream overload).
/// @param path output file
/// @param mesh the mesh
/// @param enrichment cut state (may be nullptr)
/// @param u standard nodal displacements (3n) [m]
/// @param a enriched dof values [m]
/// @throws InvalidInput when the file cannot be written
inline void writeVtu(const std::string& path, const TetMesh& mesh, const Enrichment* enrichment, const Eigen::VectorXd& u,
                     const Eigen::VectorXd& a) {
  std::ofstream out(path);
  if (!out) throw InvalidInput(path, "cannot write");
  writeVtu(out, mesh, enrichment, u, a);
  if (!out) throw InvalidInput(path, "write failed");
}

}  // namespace fulcrum::fem
