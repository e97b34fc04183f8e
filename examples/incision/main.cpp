// fulcrum-incision: a scalpel presses into a block of soft tissue held under retraction, then cuts
// along it, and the incision gapes. The XFEM body (bottom face clamped, the scalpel's contact node and
// the two retracted side faces prescribed) steps at 60 Hz; each blade position
// is a topology event (new cut elements enrich their nodes, the Schur border grows, no refactor).
// Writes incision.csv (time, contact force, enriched dofs, cut elements, step and cut-update times)
// and incision.vtu (the deformed, cut mesh for ParaView); scripts/plot_incision.py draws both.
//
//   fulcrum-incision [--out DIR] [--mesh FILE.msh] [--seconds T] [--beside-retractor]
//
// --beside-retractor runs the incision 1.5 mm from the left retracted face, inside the first element
// layer: the strip between the cut and the retractor follows the retractor and the incision opens
// (the retractor's nodes are enriched like any other: a constraint holds its own node's side).
#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "fulcrum/fem.hpp"

namespace {

using namespace fulcrum::fem;  // NOLINT(google-build-using-namespace): example

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  std::string out_dir = "incision-out", mesh_file;
  double seconds = 3.0;
  bool beside_retractor = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--out") == 0 && i + 1 < argc) out_dir = argv[++i];
    else if (std::strcmp(argv[i], "--mesh") == 0 && i + 1 < argc) mesh_file = argv[++i];
    else if (std::strcmp(argv[i], "--seconds") == 0 && i + 1 < argc) seconds = std::stod(argv[++i]);
    else if (std::strcmp(argv[i], "--beside-retractor") == 0) beside_retractor = true;
    else {
      std::fprintf(stderr, "usage: %s [--out DIR] [--mesh FILE.msh] [--seconds T] [--beside-retractor]\n", argv[0]);
      return 2;
    }
  }
  std::filesystem::create_directories(out_dir);
  try {
    // A 60 × 30 × 20 mm block with 2.5 mm elements (≈ 3.4k nodes, 10k dofs), or a Gmsh mesh.
    const TetMesh mesh = mesh_file.empty() ? makeBox(24, 12, 8, Eigen::Vector3d(0.060, 0.030, 0.020), TetPattern::kSix)
                                           : readGmsh(mesh_file).mesh;
    Eigen::Vector3d lo = mesh.nodes[0], hi = mesh.nodes[0];
    for (const auto& x : mesh.nodes) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
    std::vector<int> fixed, left, right;
    int contact = 0;
    double best = 1e9;
    const double y_cut = beside_retractor ? lo.y() + 0.0015 : 0.5 * (lo.y() + hi.y());
    const Eigen::Vector3d start(lo.x() + 0.2 * (hi.x() - lo.x()), y_cut, hi.z());
    for (int i = 0; i < mesh.nodeCount(); ++i) {
      const Eigen::Vector3d& x = mesh.nodes[static_cast<std::size_t>(i)];
      if (x.z() < lo.z() + 1e-9) {
        fixed.push_back(i);
      } else if (x.y() < lo.y() + 1e-9) {
        left.push_back(i);
      } else if (x.y() > hi.y() - 1e-9) {
        right.push_back(i);
      }
      if (x.y() > lo.y() + 1e-9 && (x - start).norm() < best) best = (x - start).norm(), contact = i;
    }
    BodyOptions o;
    o.material = Material{6.0e3, 0.45, 1.0e3};  // soft tissue: E = 6 kPa, nearly incompressible
    o.rayleigh_alpha = 2.0;
    o.rayleigh_beta = 0.002;
    o.dt = 1.0 / 60.0;
    const auto t_build = std::chrono::steady_clock::now();
    std::vector<int> prescribed{contact};  // the scalpel first, then the retracted faces
    prescribed.insert(prescribed.end(), left.begin(), left.end());
    prescribed.insert(prescribed.end(), right.begin(), right.end());
    // Three holders: the scalpel, the left and the right retractor (where the incision crosses a
    // retracted face, that retractor grips both lips; a scalpel node beside it is another holder).
    o.contact_groups.assign(prescribed.size(), 1);
    o.contact_groups[0] = 0;
    std::fill(o.contact_groups.begin() + 1 + static_cast<std::ptrdiff_t>(left.size()), o.contact_groups.end(), 2);
    XfemBody<> body(mesh, fixed, prescribed, o);
    std::printf("mesh: %d nodes, %d tetrahedra, %d dofs; assembled and factored in %.1f ms (CHOLMOD)\n", mesh.nodeCount(),
                mesh.elementCount(), 3 * mesh.nodeCount(), msSince(t_build));

    std::ofstream csv(out_dir + "/incision.csv");
    csv << "t,fx,fy,fz,enriched_dofs,cut_elements,step_ms,cut_ms\n";
    CutSurface blade;
    const double y = y_cut + 1e-4, depth = 0.4 * (hi.z() - lo.z());
    const double press = 0.5, speed = 0.010;  // 0.5 s pressing 2 mm, then cutting at 10 mm/s
    double worst_step = 0.0, worst_cut = 0.0, cut_total = 0.0;
    int cut_events = 0;
    const int steps = static_cast<int>(seconds / o.dt);
    for (int k = 1; k <= steps; ++k) {
      const double t = k * o.dt;
      // The scalpel presses 2 mm; the retractors pull the side faces 1 mm apart each.
      Eigen::VectorXd u = Eigen::VectorXd::Zero(3 * static_cast<Eigen::Index>(prescribed.size()));
      const double ramp = std::min(1.0, t / press);
      u(2) = -0.002 * ramp;
      for (std::size_t n = 1; n < prescribed.size(); ++n) u(3 * static_cast<Eigen::Index>(n) + 1) = (n <= left.size() ? -0.001 : 0.001) * ramp;
      double cut_ms = 0.0;
      if (t > press) {
        const double x = start.x() + speed * (t - press);
        if (x < hi.x() - 0.1 * (hi.x() - lo.x())) {
          blade.addBladeSegment(Eigen::Vector3d(x, y, hi.z() - depth), Eigen::Vector3d(x, y, hi.z() + 0.01));
          const auto t0 = std::chrono::steady_clock::now();
          (void)body.cut(blade);  // what the cut enriched: the example reports the body, not the change
          cut_ms = msSince(t0);
          cut_total += cut_ms;
          ++cut_events;
          worst_cut = std::max(worst_cut, cut_ms);
        }
      }
      const auto t0 = std::chrono::steady_clock::now();
      if (body.step(u) != fulcrum::Status::kOk) {
        std::fprintf(stderr, "step %d failed\n", k);
        return 1;
      }
      const double step_ms = msSince(t0);
      worst_step = std::max(worst_step, step_ms);
      const Eigen::VectorXd& f = body.reaction();
      csv << t << ',' << f(0) << ',' << f(1) << ',' << f(2) << ',' << body.enrichment().enrichedDofCount() << ','
          << body.enrichment().cutElementCount() << ',' << step_ms << ',' << cut_ms << '\n';
    }
    writeVtu(out_dir + "/incision.vtu", mesh, &body.enrichment(), body.displacement(), body.enrichedDisplacement());
    std::printf("%d steps at 60 Hz: worst step %.2f ms; %d cut events, mean %.2f ms, worst %.2f ms; refactorisations %d\n", steps,
                worst_step, cut_events, cut_events > 0 ? cut_total / cut_events : 0.0, worst_cut, body.refactorCount());
    std::printf("final: %d cut elements, %d enriched dofs, scalpel contact force (%.4f, %.4f, %.4f) N\n",
                body.enrichment().cutElementCount(),
                body.enrichment().enrichedDofCount(), body.reaction()(0), body.reaction()(1), body.reaction()(2));
    std::printf("wrote %s/incision.csv and %s/incision.vtu\n", out_dir.c_str(), out_dir.c_str());
  } catch (const fulcrum::InvalidInput& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
