// fulcrum_fem_case: runs one finite-element case with fulcrum's XfemBody and writes what it computed,
// for tests/fem/getfem/getfem_oracle.py to compare with GetFEM's solution of the same case.
//
//   fulcrum_fem_case CASE.json OUT.json
//
// CASE.json:
//   "mesh":      {"box": {"n": [nx, ny, nz], "size": [X, Y, Z], "pattern": "five" | "six"}}
//                or {"gmsh": "path.msh"} (read by fem::readGmsh)
//   "material":  {"E": Pa, "nu": -, "rho": kg/m³}
//   "fixed", "contact": {"min": [x, y, z], "max": [x, y, z]}: the nodes inside the box
//   "contact_displacement": [m, m, m] for every contact node (reached by a linear ramp over
//                "ramp_steps" steps, default 1)
//   "loads":     [{"min", "max", "force": [N, N, N]}]: a nodal force on every node inside the box
//   "scheme":    "static" | "newmark" | "backward_euler"; "dt" [s]; "steps"; "rayleigh": [α, β]
//   "cut":       {"point": [..], "normal": [..], "extent": m} a plane swept by a blade across the
//                body (a full cut), applied before the first step; optional "below": {"axis": k,
//                "value": v} keeps only the part of the plane with x_k < v (a partial cut)
//   "drop_threshold", "front_rule": the enrichment options (defaults: the library's)
//   "contact_group": "each" (default: every contact node its own holder) or "one" (one tool)
// OUT.json: the mesh (nodes, tets), the selected node ids, per step the standard displacement u (3n)
// and the contact reaction (3c), the enriched nodes, and for every fully cut element a pair of
// points just either side of the cut with fulcrum's displacement there (eq. 19).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "fulcrum/fem.hpp"

namespace {

using fulcrum::fem::CutKind;
using fulcrum::fem::CutSurface;
using fulcrum::fem::TetMesh;
using Json = nlohmann::json;

Eigen::Vector3d vec3(const Json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }

Json toJson(const Eigen::VectorXd& v) {
  Json out = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back(v(i));
  return out;
}

std::vector<int> nodesIn(const TetMesh& mesh, const Json& box) {
  const Eigen::AlignedBox3d b(vec3(box.at("min")), vec3(box.at("max")));
  std::vector<int> out;
  for (int i = 0; i < mesh.nodeCount(); ++i) {
    if (b.contains(mesh.nodes[static_cast<std::size_t>(i)])) out.push_back(i);
  }
  return out;
}

// The plane through c with normal n, swept by a blade of half-width r moved across ±r (a full cut of
// anything within r of c); with `below`, the blade spans only x_axis < value (a partial cut).
CutSurface planarCut(const Eigen::Vector3d& c, const Eigen::Vector3d& n, double r, const Json* below) {
  const Eigen::Vector3d nn = n.normalized();
  CutSurface s;
  if (below == nullptr) {
    const Eigen::Vector3d t1 = nn.unitOrthogonal(), t2 = nn.cross(t1);
    for (int k = 0; k <= 2; ++k) {
      const Eigen::Vector3d o = c + (-r + r * k) * t1;
      s.addBladeSegment(o - r * t2, o + r * t2);
    }
    return s;
  }
  // The blade edge runs in the plane from x_axis = value down to below the body, moved along the
  // plane's direction orthogonal to the axis.
  const int axis = below->at("axis").get<int>();
  const double value = below->at("value").get<double>();
  const Eigen::Vector3d e = Eigen::Vector3d::Unit(axis);
  const Eigen::Vector3d down = -(e - e.dot(nn) * nn).normalized();  // in-plane, decreasing x_axis
  const Eigen::Vector3d along = nn.cross(down).normalized();
  // The point of the plane on the line c + t·down where x_axis = value.
  const double t0 = (c(axis) - value) / -down(axis);
  const Eigen::Vector3d top = c + t0 * down;
  for (int k = 0; k <= 2; ++k) {
    const Eigen::Vector3d o = top + (-r + r * k) * along;
    s.addBladeSegment(o, o + 2.0 * r * down);
  }
  return s;
}

int run(const std::string& case_path, const std::string& out_path) {
  std::ifstream in(case_path);
  if (!in) throw std::runtime_error("cannot read " + case_path);
  const Json c = Json::parse(in);
  TetMesh mesh;
  const Json& jm = c.at("mesh");
  if (jm.contains("box")) {
    const Json& b = jm.at("box");
    const auto pattern = b.value("pattern", std::string("six")) == "five" ? fulcrum::fem::TetPattern::kFive : fulcrum::fem::TetPattern::kSix;
    mesh = fulcrum::fem::makeBox(b.at("n").at(0).get<int>(), b.at("n").at(1).get<int>(), b.at("n").at(2).get<int>(), vec3(b.at("size")), pattern);
  } else {
    mesh = fulcrum::fem::readGmsh(jm.at("gmsh").get<std::string>()).mesh;
  }
  fulcrum::fem::BodyOptions o;
  o.material.youngs_modulus = c.at("material").at("E").get<double>();
  o.material.poisson_ratio = c.at("material").at("nu").get<double>();
  o.material.density = c.at("material").value("rho", 1000.0);
  const std::string scheme = c.value("scheme", std::string("static"));
  o.scheme = scheme == "static"    ? fulcrum::fem::TimeScheme::kStatic
             : scheme == "newmark" ? fulcrum::fem::TimeScheme::kNewmark
                                   : fulcrum::fem::TimeScheme::kBackwardEuler;
  o.dt = c.value("dt", o.dt);
  if (c.contains("rayleigh")) {
    o.rayleigh_alpha = c.at("rayleigh").at(0).get<double>();
    o.rayleigh_beta = c.at("rayleigh").at(1).get<double>();
  }
  o.enrichment.drop_threshold = c.value("drop_threshold", o.enrichment.drop_threshold);
  o.enrichment.front_rule = c.value("front_rule", o.enrichment.front_rule);
  const std::vector<int> fixed = nodesIn(mesh, c.at("fixed")), contact = nodesIn(mesh, c.at("contact"));
  if (c.value("contact_group", std::string("each")) == "one") o.contact_groups.assign(contact.size(), 0);  // one tool holds them all
  fulcrum::fem::XfemBody<> body(mesh, fixed, contact, o);

  Json out;
  out["nodes"] = Json::array();
  for (const auto& x : mesh.nodes) out["nodes"].push_back({x.x(), x.y(), x.z()});
  out["tets"] = Json::array();
  for (const auto& t : mesh.elements) out["tets"].push_back({t[0], t[1], t[2], t[3]});
  out["fixed"] = fixed;
  out["contact"] = contact;

  if (c.contains("cut")) {
    const Json& jc = c.at("cut");
    const Json* below = jc.contains("below") ? &jc.at("below") : nullptr;
    (void)body.cut(planarCut(vec3(jc.at("point")), vec3(jc.at("normal")), jc.at("extent").get<double>(), below));
  }
  const auto& enr = body.enrichment();
  out["enriched"] = enr.enrichedNodes();
  int cut = 0, front = 0;
  for (int e = 0; e < mesh.elementCount(); ++e) {
    cut += enr.element(e).kind == CutKind::kCut ? 1 : 0;
    front += enr.element(e).kind == CutKind::kFront ? 1 : 0;
  }
  out["cut_elements"] = cut;
  // Volume fractions of each fully cut element on the sides n·(x − c) > 0 and < 0 (the case's plane).
  out["fractions"] = Json::array();
  if (c.contains("cut")) {
    const Eigen::Vector3d n = vec3(c.at("cut").at("normal")), p = vec3(c.at("cut").at("point"));
    for (int e = 0; e < mesh.elementCount(); ++e) {
      if (enr.element(e).kind != CutKind::kCut) continue;
      const auto& t = mesh.elements[static_cast<std::size_t>(e)];
      int a = 0;  // a node off the plane tells the orientation of fulcrum's φ
      for (int k = 1; k < 4; ++k) {
        if (std::abs(enr.phi(t[static_cast<std::size_t>(k)])) > std::abs(enr.phi(t[static_cast<std::size_t>(a)]))) a = k;
      }
      const bool same = (enr.phi(t[static_cast<std::size_t>(a)]) > 0.0) == (n.dot(mesh.nodes[static_cast<std::size_t>(t[static_cast<std::size_t>(a)])] - p) > 0.0);
      const double fp = enr.element(e).fraction, fn = enr.element(e).negative_fraction;
      out["fractions"].push_back({{"element", e}, {"positive", same ? fp : fn}, {"negative", same ? fn : fp}});
    }
  }
  out["front_elements"] = front;

  Eigen::VectorXd f = Eigen::VectorXd::Zero(3 * mesh.nodeCount());
  for (const Json& load : c.value("loads", Json::array())) {
    for (int i : nodesIn(mesh, load)) f.segment<3>(3 * i) += vec3(load.at("force"));
  }
  const Eigen::Vector3d g = vec3(c.at("contact_displacement"));
  const int steps = c.value("steps", 1), ramp = std::max(1, c.value("ramp_steps", 1));
  out["steps"] = Json::array();
  for (int k = 0; k < steps; ++k) {
    Eigen::VectorXd uc(3 * static_cast<Eigen::Index>(contact.size()));
    for (std::size_t a = 0; a < contact.size(); ++a) uc.segment<3>(3 * static_cast<Eigen::Index>(a)) = std::min(1.0, (k + 1.0) / ramp) * g;
    const fulcrum::Status s = body.step(uc, &f);
    if (s != fulcrum::Status::kOk) throw std::runtime_error(std::string("step failed: ") + std::string(fulcrum::core::toString(s)));
    out["steps"].push_back({{"u", toJson(body.displacement())}, {"reaction", toJson(body.reaction())}});
  }

  // Points just either side of the cut in each fully cut element: the centroid of the section moved
  // by ±δ along the gradient of the interpolated φ.
  out["points"] = Json::array();
  for (int e = 0; e < mesh.elementCount(); ++e) {
    if (enr.element(e).kind != CutKind::kCut) continue;
    const auto& t = mesh.elements[static_cast<std::size_t>(e)];
    Eigen::Matrix3d J;
    for (int k = 0; k < 3; ++k) J.col(k) = mesh.nodes[static_cast<std::size_t>(t[k + 1])] - mesh.nodes[static_cast<std::size_t>(t[0])];
    Eigen::Vector4d phi;
    for (int a = 0; a < 4; ++a) phi(a) = enr.phi(t[static_cast<std::size_t>(a)]);
    // φ(x) = φ0 + gᵀ(x − x0) with g = J⁻ᵀ (φ1 − φ0, φ2 − φ0, φ3 − φ0).
    const Eigen::Vector3d dphi(phi(1) - phi(0), phi(2) - phi(0), phi(3) - phi(0));
    const Eigen::Vector3d grad = J.transpose().inverse() * dphi;
    if (!(grad.norm() > 0.0)) continue;
    // The centroid of the section polygon (the edge crossings of φ = 0): on the cut, inside e.
    Eigen::Vector3d on = Eigen::Vector3d::Zero();
    int crossings = 0;
    for (int a = 0; a < 4; ++a) {
      for (int b = a + 1; b < 4; ++b) {
        if ((phi(a) > 0.0) == (phi(b) > 0.0)) continue;
        const double s = phi(a) / (phi(a) - phi(b));
        on += mesh.nodes[static_cast<std::size_t>(t[a])] + s * (mesh.nodes[static_cast<std::size_t>(t[b])] - mesh.nodes[static_cast<std::size_t>(t[a])]);
        ++crossings;
      }
    }
    if (crossings < 3) continue;
    on /= crossings;
    const double h = std::cbrt(std::abs(J.determinant()));
    for (const double side : {1.0, -1.0}) {
      // δ from 1e-3·h down until the point is inside the element (a sliver's side is thin).
      for (double delta = 1e-3 * h; delta > 1e-12 * h; delta *= 0.1) {
        const Eigen::Vector3d x = on + side * delta * grad.normalized();
        const Eigen::Vector3d l = J.inverse() * (x - mesh.nodes[static_cast<std::size_t>(t[0])]);
        const Eigen::Vector4d b(1.0 - l.sum(), l(0), l(1), l(2));
        if (b.minCoeff() <= 0.0) continue;
        const Eigen::Vector3d u = enr.displacementAt(e, b, b.dot(phi) > 0.0, body.displacement(), body.enrichedDisplacement());
        out["points"].push_back({{"element", e}, {"x", {x.x(), x.y(), x.z()}}, {"u", {u.x(), u.y(), u.z()}}, {"side", side}});
        break;
      }
    }
  }
  std::ofstream os(out_path);
  os.precision(17);
  os << out.dump();
  if (!os) throw std::runtime_error("cannot write " + out_path);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: fulcrum_fem_case CASE.json OUT.json\n");
    return 2;
  }
  try {
    return run(argv[1], argv[2]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fulcrum_fem_case: %s: %s\n", argv[1], e.what());
    return 1;
  }
}
