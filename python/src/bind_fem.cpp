// fulcrum.fem: tetrahedral meshes (structured boxes, Gmsh files), the cuttable XFEM body of
// [Paper] §4.1 (static and dynamic steps, cuts by a blade's sweep, the contact force of the haptic
// loop) and VTU output. The body solves with CHOLMOD.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/stl.h>

#include "common.hpp"
#include "fulcrum/fem.hpp"

namespace fulcrum::python {
namespace {

using namespace fem;  // NOLINT(google-build-using-namespace): binding TU

py::array_t<int> elementsArray(const TetMesh& mesh) {
  py::array_t<int> a({static_cast<py::ssize_t>(mesh.elements.size()), py::ssize_t(4)});
  for (std::size_t i = 0; i < mesh.elements.size(); ++i)
    for (std::size_t j = 0; j < 4; ++j) a.mutable_at(static_cast<py::ssize_t>(i), static_cast<py::ssize_t>(j)) = mesh.elements[i][j];
  return a;
}

Eigen::VectorXd vectorX(const py::handle& obj, const char* name, Eigen::Index size) {
  const Array a = shaped(obj, name, {static_cast<py::ssize_t>(size)});
  return Eigen::Map<const Eigen::VectorXd>(a.data(), size);
}

/// (k, 3) displacements as rows, from a 3k vector.
py::array_t<double> rows(const Eigen::VectorXd& v) {
  const auto k = static_cast<py::ssize_t>(v.size() / 3);
  py::array_t<double> a({k, py::ssize_t(3)});
  std::copy(v.data(), v.data() + v.size(), a.mutable_data());
  return a;
}

/// The body with the mesh it keeps by reference.
class Body {
 public:
  Body(const TetMesh& mesh, const std::vector<int>& fixed, const std::vector<int>& contact, const BodyOptions& options)
      : mesh_(std::make_unique<TetMesh>(mesh)), body_(std::make_unique<XfemBody<>>(*mesh_, fixed, contact, options)) {}

  Status step(const py::handle& u_contact, const py::handle& f) {
    const Eigen::VectorXd u = contactVector(u_contact);
    if (f.is_none()) return body_->step(u);
    const Eigen::VectorXd force = vectorX(forceRows(f), "f", 3 * mesh_->nodeCount());
    return body_->step(u, &force);
  }
  py::array_t<double> contactForce(const py::handle& u_contact) const {
    Eigen::VectorXd f(body_->reaction().size());
    check(body_->contactForce(contactVector(u_contact), f), "contact_force");
    return rows(f);
  }
  py::dict cut(const CutSurface& s) {
    const EnrichmentChange c = body_->cut(s);
    py::dict d;
    d["added"] = c.added;
    d["changed"] = c.changed;
    d["removed"] = c.removed;
    return d;
  }
  void writeVtu(const std::string& path) const {
    fem::writeVtu(path, *mesh_, &body_->enrichment(), body_->displacement(), body_->enrichedDisplacement());
  }
  [[nodiscard]] const XfemBody<>& body() const { return *body_; }
  [[nodiscard]] const TetMesh& mesh() const { return *mesh_; }

 private:
  Eigen::VectorXd contactVector(const py::handle& obj) const {
    return vectorX(forceRows(obj), "u_contact", body_->reaction().size());  // 3 per contact node
  }
  /// (k, 3) rows or a flat 3k vector, flattened.
  static py::object forceRows(const py::handle& obj) {
    const Array a = Array::ensure(obj);
    if (a && a.ndim() == 2 && a.shape(1) == 3) return a.attr("reshape")(-1);
    return py::reinterpret_borrow<py::object>(obj);
  }

  std::unique_ptr<TetMesh> mesh_;
  std::unique_ptr<XfemBody<>> body_;
};

}  // namespace

void bindFem(py::module_& m) {
  py::enum_<TetPattern>(m, "TetPattern", "How the box generator splits each cube.")
      .value("FIVE", TetPattern::kFive)
      .value("SIX", TetPattern::kSix);
  py::class_<TetMesh>(m, "TetMesh", "A linear tetrahedral mesh: nodes (n, 3) [m] and elements (m, 4).")
      .def(py::init([](const py::handle& nodes, const py::handle& elements) {
        const std::vector<Eigen::Vector3d> x = vectors3(nodes, "nodes");
        const auto e = py::array_t<long long, py::array::c_style | py::array::forcecast>::ensure(elements);
        if (!e || e.ndim() != 2 || e.shape(1) != 4) throw py::value_error("elements: expected an (m, 4) integer array");
        TetMesh mesh;
        mesh.nodes = x;
        const auto n = static_cast<long long>(x.size());
        for (py::ssize_t i = 0; i < e.shape(0); ++i) {
          Tet t{};
          for (py::ssize_t j = 0; j < 4; ++j) {
            const long long v = e.at(i, j);
            if (v < 0 || v >= n)
              throw InvalidInput("element " + std::to_string(i), "node " + std::to_string(v) + " is out of range");
            t[static_cast<std::size_t>(j)] = static_cast<int>(v);
          }
          mesh.elements.push_back(t);
        }
        mesh.validate();
        return mesh;
      }), py::arg("nodes"), py::arg("elements"), "A validated mesh (InvalidInput names the first bad node or element).")
      .def_property_readonly("nodes", [](const TetMesh& mesh) { return rows3(mesh.nodes); }, "(n, 3) [m]")
      .def_property_readonly("elements", &elementsArray)
      .def_property_readonly("node_count", &TetMesh::nodeCount)
      .def_property_readonly("element_count", &TetMesh::elementCount)
      .def("volume", [](const TetMesh& mesh, int e) {
        if (e < 0 || e >= mesh.elementCount()) throw py::index_error("element " + std::to_string(e));
        return mesh.volume(e);
      }, py::arg("element"), "Signed volume [m^3].");
  m.def("make_box", [](int nx, int ny, int nz, const py::handle& size, TetPattern p) {
    return makeBox(nx, ny, nz, vec<3>(size, "size"), p);
  }, py::arg("nx"), py::arg("ny"), py::arg("nz"), py::arg("size"), py::arg("pattern") = TetPattern::kSix,
        "A structured box [0, size] of nx*ny*nz cubes; node (i, j, k) is i + (nx+1)(j + (ny+1)k).");
  m.def("read_gmsh", [](const std::string& path) {
    GmshMesh g = readGmsh(path);
    return py::make_tuple(g.mesh, g.node_tags, g.element_entity);
  }, py::arg("path"), "A Gmsh 4.1 / 2.2 file: (mesh, node tags, element entities).");

  py::class_<Material>(m, "Material", "An isotropic linear elastic material.")
      .def(py::init<>())
      .def_readwrite("youngs_modulus", &Material::youngs_modulus, "E [Pa]")
      .def_readwrite("poisson_ratio", &Material::poisson_ratio, "nu in (-1, 0.5)")
      .def_readwrite("density", &Material::density, "rho [kg/m^3]");
  py::enum_<TimeScheme>(m, "TimeScheme", "Time integration of eq. (21).")
      .value("STATIC", TimeScheme::kStatic)
      .value("NEWMARK", TimeScheme::kNewmark)
      .value("BACKWARD_EULER", TimeScheme::kBackwardEuler);
  py::enum_<MassKind>(m, "MassKind")
      .value("CONSISTENT", MassKind::kConsistent)
      .value("LUMPED", MassKind::kLumped);
  py::class_<BodyOptions>(m, "BodyOptions", "Material, damping, time scheme and solver of an XfemBody.")
      .def(py::init<>())
      .def_readwrite("material", &BodyOptions::material)
      .def_readwrite("mass", &BodyOptions::mass)
      .def_readwrite("rayleigh_alpha", &BodyOptions::rayleigh_alpha, "[1/s]")
      .def_readwrite("rayleigh_beta", &BodyOptions::rayleigh_beta, "[s]")
      .def_readwrite("scheme", &BodyOptions::scheme)
      .def_readwrite("dt", &BodyOptions::dt, "[s]")
      .def_readwrite("max_border", &BodyOptions::max_border)
      .def_readwrite("background_at", &BodyOptions::background_at)
      .def_readwrite("refactor_every_cut", &BodyOptions::refactor_every_cut)
      .def_readwrite("contact_groups", &BodyOptions::contact_groups, "holder id per contact node (empty: each its own)");

  py::class_<CutSurface>(m, "CutSurface", "The surface swept by a straight blade edge.")
      .def(py::init<>())
      .def("add_blade_segment", [](CutSurface& s, const py::handle& tip, const py::handle& heel) {
        s.addBladeSegment(vec<3>(tip, "tip"), vec<3>(heel, "heel"));
      }, py::arg("tip"), py::arg("heel"), "Appends a blade position (tip inside the tissue, heel) [m].")
      .def_property_readonly("triangle_count", &CutSurface::triangleCount)
      .def_property_readonly("segment_count", &CutSurface::segmentCount);

  py::class_<Body>(m, "XfemBody", "A linear elastic body that can be cut (the mesh is copied into it).")
      .def(py::init<const TetMesh&, const std::vector<int>&, const std::vector<int>&, const BodyOptions&>(),
           py::arg("mesh"), py::arg("fixed"), py::arg("contact"), py::arg("options") = BodyOptions{},
           "fixed: clamped nodes; contact: nodes that follow the tool (their reaction is reported).")
      .def("step_status", &Body::step, py::arg("u_contact"), py::arg("f") = py::none(),
           "One step with the contact nodes at u_contact ((c, 3) or (3c,) [m]) and optional nodal forces f "
           "((n, 3) [N]); returns the Status.")
      .def("step", [](Body& b, const py::handle& u, const py::handle& f) { check(b.step(u, f), "step"); },
           py::arg("u_contact"), py::arg("f") = py::none(), "As step_status; raises StatusError.")
      .def("cut", &Body::cut, py::arg("surface"),
           "Applies the blade's sweep so far: {'added', 'changed', 'removed'} enriched nodes.")
      .def("contact_force", &Body::contactForce, py::arg("u_contact"),
           "(c, 3) [N]: the haptic loop's force, the last reaction plus K*(u_contact - u_last).")
      .def_property_readonly("reaction", [](const Body& b) { return rows(b.body().reaction()); }, "(c, 3) [N]")
      .def_property_readonly("displacement", [](const Body& b) { return rows(b.body().displacement()); }, "(n, 3) [m]")
      .def_property_readonly("enriched_displacement", [](const Body& b) { return rows(b.body().enrichedDisplacement()); },
                             "(k, 3) [m], by slot")
      .def_property_readonly("contact_stiffness", [](const Body& b) { return array2(b.body().contactStiffness()); },
                             "(3c, 3c) [N/m]")
      .def_property_readonly("cut_element_count", [](const Body& b) { return b.body().enrichment().cutElementCount(); })
      .def_property_readonly("enriched_node_count", [](const Body& b) { return b.body().enrichment().enrichedNodeCount(); })
      .def_property_readonly("refactor_count", [](const Body& b) { return b.body().refactorCount(); })
      .def("energy", [](const Body& b) { return b.body().energy(); }, "Kinetic + strain energy [J].")
      .def_property_readonly("mesh", [](const Body& b) { return b.mesh(); })
      .def("write_vtu", &Body::writeVtu, py::arg("path"), "The deformed, cut body as VTU (ParaView).");
}

}  // namespace fulcrum::python
