// The Gmsh reader: formats 4.1 and 2.2 give the same mesh; other element types are skipped; errors
// name the line. The VTU writer splits cut elements into their pieces.
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "fulcrum/fem/gmsh.hpp"
#include "fulcrum/fem/vtu.hpp"
#include "test_support.hpp"

namespace fulcrum::fem {
namespace {

// A 2×1×1 box written by hand in Gmsh's layouts, with node tags offset by 100 and a triangle and
// a point element that must be skipped.
std::string msh41(const TetMesh& m) {
  std::ostringstream s;
  s << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Entities\n0 0 0 1\n1 0 0 0 2 1 1 0 0\n$EndEntities\n";
  s << "$Nodes\n1 " << m.nodeCount() << " 101 " << 100 + m.nodeCount() << "\n3 1 0 " << m.nodeCount() << "\n";
  for (int i = 0; i < m.nodeCount(); ++i) s << 101 + i << "\n";
  for (const auto& x : m.nodes) s << x.x() << " " << x.y() << " " << x.z() << "\n";
  s << "$EndNodes\n$Elements\n3 " << m.elementCount() + 2 << " 1 " << m.elementCount() + 2 << "\n";
  s << "0 1 15 1\n1 101\n2 1 2 1\n2 101 102 103\n3 1 4 " << m.elementCount() << "\n";
  for (int e = 0; e < m.elementCount(); ++e) {
    const Tet& t = m.elements[static_cast<std::size_t>(e)];
    s << 3 + e << " " << 101 + t[0] << " " << 101 + t[1] << " " << 101 + t[2] << " " << 101 + t[3] << "\n";
  }
  s << "$EndElements\n";
  return s.str();
}

std::string msh22(const TetMesh& m) {
  std::ostringstream s;
  s << "$MeshFormat\r\n2.2 0 8\r\n$EndMeshFormat\r\n$PhysicalNames\r\n1\r\n3 7 \"tissue\"\r\n$EndPhysicalNames\r\n";
  s << "$Nodes\n" << m.nodeCount() << "\n";
  for (int i = 0; i < m.nodeCount(); ++i) {
    const auto& x = m.nodes[static_cast<std::size_t>(i)];
    s << 101 + i << " " << x.x() << " " << x.y() << " " << x.z() << "\n";
  }
  s << "$EndNodes\n$Elements\n" << m.elementCount() + 1 << "\n1 2 2 7 1 101 102 103\n";
  for (int e = 0; e < m.elementCount(); ++e) {
    const Tet& t = m.elements[static_cast<std::size_t>(e)];
    s << 2 + e << " 4 2 7 1 " << 101 + t[0] << " " << 101 + t[1] << " " << 101 + t[2] << " " << 101 + t[3] << "\n";
  }
  s << "$EndElements\n";
  return s.str();
}

using fulcrum::test::invalidInputMessage;

TEST(Gmsh, BothFormatsReadTheSameMesh) {
  const TetMesh box = makeBox(2, 1, 1, Eigen::Vector3d(0.02, 0.01, 0.01), TetPattern::kFive);
  for (const std::string& text : {msh41(box), msh22(box)}) {
    std::istringstream in(text);
    const GmshMesh g = readGmsh(in, "box.msh");
    ASSERT_EQ(g.mesh.nodeCount(), box.nodeCount());
    ASSERT_EQ(g.mesh.elementCount(), box.elementCount());
    for (int i = 0; i < box.nodeCount(); ++i) {
      EXPECT_EQ(g.node_tags[static_cast<std::size_t>(i)], 101 + i);
      EXPECT_LE((g.mesh.nodes[static_cast<std::size_t>(i)] - box.nodes[static_cast<std::size_t>(i)]).norm(), 1e-15);
    }
    EXPECT_EQ(g.mesh.elements, box.elements);
  }
}

TEST(Gmsh, ErrorsNameTheLine) {
  const TetMesh box = makeBox(1, 1, 1, Eigen::Vector3d(0.01, 0.01, 0.01), TetPattern::kSix);
  const auto read = [](const std::string& text) {
    std::istringstream in(text);
    return readGmsh(in, "bad.msh");
  };
  EXPECT_NE(invalidInputMessage([] {
              std::istringstream in("$MeshFormat\n4.1 1 8\n$EndMeshFormat\n");
              (void)readGmsh(in, "bad.msh");
            }).find("bad.msh:2: binary"),
            std::string::npos);
  EXPECT_NE(invalidInputMessage([&] { (void)read("$MeshFormat\n3.0 0 8\n$EndMeshFormat\n"); }).find("unsupported"), std::string::npos);
  std::string t = msh22(box);
  t.replace(t.find("101 0 0 0"), 9, "101 0 zero 0");
  EXPECT_NE(invalidInputMessage([&] { (void)read(t); }).find("bad.msh:10: malformed node coordinates"), std::string::npos) << invalidInputMessage([&] { (void)read(t); });
  t = msh41(box);
  t.replace(t.rfind("101 "), 4, "999 ");
  EXPECT_NE(invalidInputMessage([&] { (void)read(t); }).find("unknown node tag 999"), std::string::npos);
  // An inverted tetrahedron: the error names the element's line in the file.
  TetMesh inv = box;
  std::swap(inv.elements[2][0], inv.elements[2][1]);
  const std::string msg = invalidInputMessage([&] { (void)read(msh22(inv)); });
  EXPECT_NE(msg.find("bad.msh:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("inverted"), std::string::npos) << msg;
  EXPECT_NE(invalidInputMessage([&] { (void)read("$Nodes\n"); }).find("before $MeshFormat"), std::string::npos);
  EXPECT_NE(invalidInputMessage([&] { (void)read("hello\n"); }).find("not a Gmsh mesh"), std::string::npos);
  EXPECT_NE(invalidInputMessage([] { (void)readGmsh(std::string("/nonexistent/x.msh")); }).find("cannot open"), std::string::npos);
  t = msh22(box);
  t.replace(t.find(" 4 2 7 1 "), 9, " 11 2 7 1 ");
  EXPECT_NE(invalidInputMessage([&] { (void)read(t); }).find("quadratic"), std::string::npos);
}

}  // namespace
}  // namespace fulcrum::fem

namespace fulcrum::fem {
namespace {

TEST(Vtu, CutElementsAreWrittenAsTheirTwoPieces) {
  const TetMesh mesh = makeBox(2, 1, 1, Eigen::Vector3d(0.02, 0.01, 0.01), TetPattern::kSix);
  Assembler as(mesh, Material{});
  SparseMatrix K = as.pattern(), M = as.pattern();
  as.assemble(K, M);
  Enrichment enr(as, {});
  CutSurface s;
  s.addBladeSegment(Eigen::Vector3d(0.0101, -0.01, -0.01), Eigen::Vector3d(0.0101, -0.01, 0.03));
  s.addBladeSegment(Eigen::Vector3d(0.0101, 0.03, -0.01), Eigen::Vector3d(0.0101, 0.03, 0.03));
  (void)enr.update(s);
  ASSERT_EQ(enr.cutElementCount(), 6);
  const Eigen::VectorXd u = Eigen::VectorXd::Zero(3 * mesh.nodeCount()), a = Eigen::VectorXd::Ones(enr.enrichedDofCount()) * 1e-3;
  std::ostringstream out;
  writeVtu(out, mesh, &enr, u, a);
  const std::string vtu = out.str();
  EXPECT_NE(vtu.find("<VTKFile type=\"UnstructuredGrid\""), std::string::npos);
  // 6 uncut elements, and each cut element as 1 + 3 or 3 + 3 pieces.
  const auto cells = std::stoi(vtu.substr(vtu.find("NumberOfCells=\"") + 15));
  EXPECT_GE(cells, 6 + 6 * 4);
  EXPECT_LE(cells, 6 + 6 * 6);
  EXPECT_THROW(writeVtu("/nonexistent/dir/x.vtu", mesh, &enr, u, a), InvalidInput);
}

}  // namespace
}  // namespace fulcrum::fem
