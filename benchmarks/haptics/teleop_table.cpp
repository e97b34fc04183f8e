// fulcrum_teleop_table: the teleoperation comparison of docs/haptics.md. Runs the 1 kHz simulation
// (haptics/teleoperation.hpp) for every method, round trip and network condition, 5 seeds per cell,
// against the same run without delay, and prints Markdown tables of mean ± sd. The incision's tissue
// takes its indentation stiffness K* from an fem body (a clamped block, the scalpel's contact node).
//
//   fulcrum_teleop_table [--seeds N] [--update docs/haptics.md]
//
// --update replaces the text between "<!-- teleop-table:begin -->" and "<!-- teleop-table:end -->".
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "fulcrum/fem/mesh.hpp"
#include "fulcrum/fem/xfem_body.hpp"
#include "fulcrum/sim/teleoperation.hpp"

using namespace fulcrum;
using namespace fulcrum::haptics;
using namespace fulcrum::sim;

namespace {

struct Stat {
  double mean = 0, sd = 0;
};
Stat stat(const std::vector<double>& v) {
  Stat s;
  for (double x : v) s.mean += x;
  s.mean /= static_cast<double>(v.size());
  for (double x : v) s.sd += (x - s.mean) * (x - s.mean);
  s.sd = v.size() > 1 ? std::sqrt(s.sd / static_cast<double>(v.size() - 1)) : 0.0;
  return s;
}
std::string cell(const std::vector<double>& v, int digits, double scale = 1.0) {
  if (std::isnan(v.front())) return "—";
  std::vector<double> w;
  for (double x : v) w.push_back(std::min(x * scale, 9.99e3));  // a diverged run prints as ≥ 9990
  const Stat s = stat(w);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f ± %.*f", digits, s.mean, digits, s.sd);
  return buf;
}

struct Cell {
  std::vector<double> rmse, stiffness, peak, pos, drift, hf, energy, free_air, tear, energy_ratio;
};

Cell run(TeleopOptions o, int seeds) {
  Cell c;
  for (int s = 1; s <= seeds; ++s) {
    o.seed = static_cast<std::uint64_t>(s);
    TeleopOptions ref = o;
    ref.method = FeedbackMethod::kRaw;
    ref.network = {};
    const TeleopMetrics m = compareTeleoperation(simulateTeleoperation(o), simulateTeleoperation(ref));
    c.rmse.push_back(m.force_rmse);
    c.stiffness.push_back(m.stiffness_ratio);
    c.peak.push_back(m.peak_ratio);
    c.pos.push_back(m.position_error);
    c.drift.push_back(m.drift);
    c.hf.push_back(m.hf_ratio);
    c.energy.push_back(m.channel_energy);
    c.free_air.push_back(m.free_air_force);
    c.tear.push_back(m.tear_time);
    c.energy_ratio.push_back(m.energy_ratio);
  }
  return c;
}

constexpr FeedbackMethod kMethods[] = {FeedbackMethod::kCompensated, FeedbackMethod::kRaw,
                                       FeedbackMethod::kLowPass, FeedbackMethod::kWaveVariables,
                                       FeedbackMethod::kPassivityOnly};
constexpr double kRoundTrips[] = {0.0, 0.05, 0.15, 0.3, 0.6};

void header(std::ostringstream& out) {
  out << "| method | RTT [ms] | force RMSE [N] | stiffness / true (as rendered) | peak / undelayed | "
         "position error [mm] | drift [mm] | HF force / undelayed | channel energy [mJ] |\n"
      << "|---|---|---|---|---|---|---|---|---|\n";
}
void row(std::ostringstream& out, FeedbackMethod m, double rtt, const Cell& c) {
  out << "| " << methodName(m) << " | " << static_cast<int>(std::lround(rtt * 1e3)) << " | "
      << cell(c.rmse, 3) << " | " << cell(c.stiffness, 2) << " | " << cell(c.peak, 2) << " | "
      << cell(c.pos, 2, 1e3) << " | " << cell(c.drift, 3, 1e3) << " | " << cell(c.hf, 2) << " | "
      << cell(c.energy, 1, 1e3) << " |\n";
}

// Issue 21's table: the goals' metrics, worst seed beside the mean.
std::string worst(const std::vector<double>& v, int digits, bool lowest = false) {
  if (std::isnan(v.front())) return "—";
  double w = v.front();
  for (double x : v) w = lowest ? std::min(w, x) : std::max(w, x);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, w);
  return buf;
}
void header21(std::ostringstream& out) {
  out << "| scenario | method | RTT [ms] | force RMSE [N] | stiffness / undelayed | free-air force, max [N] | "
         "time to feel the tear, max [s] | energy into the hand / undelayed loading work, max | HF force / undelayed, max |\n"
      << "|---|---|---|---|---|---|---|---|---|\n";
}
void row21(std::ostringstream& out, const char* name, FeedbackMethod m, double rtt, const Cell& c) {
  double lo = 1e9, hi = -1e9;
  for (double x : c.stiffness) lo = std::min(lo, x), hi = std::max(hi, x);
  char k[48] = "—";
  if (!std::isnan(c.stiffness.front())) std::snprintf(k, sizeof k, "%.2f–%.2f", lo, hi);
  out << "| " << name << " | " << methodName(m) << " | " << static_cast<int>(std::lround(rtt * 1e3)) << " | "
      << cell(c.rmse, 3) << " (≤ " << worst(c.rmse, 3) << ") | " << k << " | " << worst(c.free_air, 3) << " | "
      << worst(c.tear, 3) << " | " << worst(c.energy_ratio, 3) << " | " << worst(c.hf, 2) << " |\n";
}

// The incision tissue's K*: a 40 × 40 × 20 mm block (2.5 mm tetrahedra), bottom clamped, the contact
// node at the top centre; E scaled so that the normal stiffness is 1000 N/m (K* is linear in E).
Eigen::Matrix3d incisionStiffness() {
  const fem::TetMesh mesh = fem::makeBox(16, 16, 8, Eigen::Vector3d(0.04, 0.04, 0.02), fem::TetPattern::kSix);
  std::vector<int> fixed;
  int contact = 0;
  double best = 1e9;
  for (int i = 0; i < mesh.nodeCount(); ++i) {
    const Eigen::Vector3d& x = mesh.nodes[static_cast<std::size_t>(i)];
    if (x.z() < 1e-9) fixed.push_back(i);
    const double d = (x - Eigen::Vector3d(0.02, 0.02, 0.02)).norm();
    if (d < best) best = d, contact = i;
  }
  fem::BodyOptions o;
  o.material = fem::Material{1.0e4, 0.45, 1.0e3};
  o.scheme = fem::TimeScheme::kStatic;
  const fem::XfemBody<> body(mesh, fixed, {contact}, o);
  const Eigen::Matrix3d k = body.contactStiffness();
  return k * (1000.0 / k(2, 2));
}

}  // namespace

int main(int argc, char** argv) {
  int seeds = 5;
  std::string update;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--seeds" && i + 1 < argc) {
      seeds = std::atoi(argv[++i]);
    } else if (a == "--update" && i + 1 < argc) {
      update = argv[++i];
    } else {
      std::fprintf(stderr, "usage: %s [--seeds N] [--update docs/haptics.md]\n", argv[0]);
      return 2;
    }
  }
  if (seeds < 1) {
    std::fprintf(stderr, "--seeds must be at least 1\n");
    return 2;
  }
  std::ostringstream out;
  out << "Generated by `build/benchmarks/fulcrum_teleop_table --seeds " << seeds
      << " --update docs/haptics.md`: " << seeds
      << " seeds per cell, mean ± sd; every run is compared with the same scenario and seed over a perfect "
         "link with raw feedback.\n\n";

  TeleopOptions base;
  out << "**Palpation of 1000 N/m tissue, no jitter, no loss.**\n\n";
  header(out);
  for (FeedbackMethod m : kMethods) {
    for (double rtt : kRoundTrips) {
      TeleopOptions o = base;
      o.method = m;
      o.network.round_trip = rtt;
      row(out, m, rtt, run(o, seeds));
    }
  }
  out << "\n**Palpation of 1000 N/m tissue, 20 % jitter, 5 % loss each way** (the stability condition).\n\n";
  header(out);
  for (FeedbackMethod m : kMethods) {
    for (double rtt : kRoundTrips) {
      if (rtt == 0.0) continue;
      TeleopOptions o = base;
      o.method = m;
      o.network = {rtt, 0.2, 0.05};
      row(out, m, rtt, run(o, seeds));
    }
  }
  out << "\n**Palpation of 1000 N/m tissue, 150 ms RTT, 10 % jitter, 1 % loss, one 200 ms outage at 3 s "
         "(both ways).**\n\n";
  header(out);
  for (FeedbackMethod m : kMethods) {
    TeleopOptions o = base;
    o.method = m;
    o.network = {0.15, 0.1, 0.01, true};
    row(out, m, 0.15, run(o, seeds));
  }
  const Eigen::Matrix3d k_star = incisionStiffness();
  struct Scenario {
    const char* name;
    TeleopScenario scenario;
    double stiffness;
  };
  const Scenario scenarios[] = {
      {"Palpation of 300 N/m tissue", TeleopScenario::kPalpation, 300},
      {"Palpation of 3000 N/m tissue", TeleopScenario::kPalpation, 3000},
      {"Stiffness step 1000 → 1500 N/m at 3.5 s (stiffness: second half)", TeleopScenario::kStiffnessStep,
       1000},
      {"Beating surface, ±1.5 mm at 1.2 Hz, 1000 N/m", TeleopScenario::kBeatingSurface, 1000},
      {"Incision (K* from the fem block, rupture 2.5 N, eq. 23 ε = 150 N/m, τ = 4000 N·s/m²)",
       TeleopScenario::kIncision, 1000}};
  for (const Scenario& s : scenarios) {
    out << "\n**" << s.name << "; 10 % jitter, 1 % loss.**\n\n";
    header(out);
    for (FeedbackMethod m : kMethods) {
      for (double rtt : {0.15, 0.6}) {
        TeleopOptions o = base;
        o.scenario = s.scenario;
        o.tissue_stiffness = s.stiffness;
        o.incision_stiffness = k_star;
        o.method = m;
        o.network = {rtt, 0.1, 0.01};
        row(out, m, rtt, run(o, seeds));
      }
    }
  }
  // Issue 21: tissue and surfaces the local model was not tuned to.
  out << "\n**Untuned tissue (issue 21): the model's prior is Kelvin–Voigt, 20 % soft, its surface at 0; "
         "10 % jitter, 2 % loss.** Stiffness: the range over the seeds (Kelvin–Voigt truth: over the true k "
         "as rendered; otherwise over the undelayed run's slope); the other metrics' worst seed.\n\n";
  header21(out);
  struct Untuned {
    const char* name;
    TeleopOptions o;
  };
  std::vector<Untuned> untuned;
  TeleopOptions u = base;
  u.network = {0.15, 0.1, 0.02};
  untuned.push_back({"Kelvin–Voigt", u});
  TeleopOptions v = u;
  v.tissue_law = TissueLaw::kExponential;
  untuned.push_back({"exponential", v});
  v = u;
  v.tissue_law = TissueLaw::kHuntCrossley;
  untuned.push_back({"Hunt–Crossley n = 1.5", v});
  v = u;
  v.surface_offset = 1.5e-3;
  untuned.push_back({"surface 1.5 mm deeper", v});
  v = u;
  v.surface_offset = -1.5e-3;
  untuned.push_back({"surface 1.5 mm shallower", v});
  v = u;
  v.scenario = TeleopScenario::kTear;
  untuned.push_back({"tear to 0.5 k at 2 N", v});
  v = u;
  v.scenario = TeleopScenario::kIncision;
  v.incision_stiffness = k_star;
  untuned.push_back({"incision", v});
  for (const Untuned& t : untuned) {
    for (FeedbackMethod m : kMethods) {
      for (double rtt : {0.15, 0.4}) {
        TeleopOptions o = t.o;
        o.method = m;
        o.network.round_trip = rtt;
        row21(out, t.name, m, rtt, run(o, seeds));
      }
    }
  }
  {
    // The previous defaults: trusting the prior's surface until a report contradicts it, the rendered
    // law rising over 50 cycles, the one-cycle passivity damper.
    TeleopOptions g = u;
    g.contact.confirm_contact = false;
    g.contact.rise_cycles = 50.0;
    g.passivity.payback_time = 0.0;
    out << "\nThe previous defaults for comparison — trusting the prior (`confirm_contact` off), "
           "`rise_cycles` 50, the one-cycle passivity damper (`payback_time` 0):\n\n";
    header21(out);
    const struct {
      const char* name;
      double offset;
    } surfaces[] = {{"Kelvin–Voigt, trusting the prior", 0.0},
                    {"surface 1.5 mm deeper, trusting the prior", 1.5e-3},
                    {"surface 1.5 mm shallower, trusting the prior", -1.5e-3}};
    for (const auto& sf : surfaces) {
      g.surface_offset = sf.offset;
      for (double rtt : {0.15, 0.4}) {
        g.network.round_trip = rtt;
        row21(out, sf.name, FeedbackMethod::kCompensated, rtt, run(g, seeds));
      }
    }
  }
  char kbuf[160];
  std::snprintf(kbuf, sizeof kbuf,
                "\nThe incision's K* (N/m, rows): (%.0f %.0f %.0f; %.0f %.0f %.0f; %.0f %.0f %.0f).\n",
                k_star(0, 0), k_star(0, 1), k_star(0, 2), k_star(1, 0), k_star(1, 1), k_star(1, 2),
                k_star(2, 0), k_star(2, 1), k_star(2, 2));
  out << kbuf;

  const std::string table = out.str();
  std::fputs(table.c_str(), stdout);
  if (!update.empty()) {
    std::ifstream in(update);
    if (!in) {
      std::fprintf(stderr, "cannot read %s\n", update.c_str());
      return 1;
    }
    std::string doc((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string begin = "<!-- teleop-table:begin -->\n", end = "<!-- teleop-table:end -->";
    const auto b = doc.find(begin), e = doc.find(end);
    if (b == std::string::npos || e == std::string::npos || e < b) {
      std::fprintf(stderr, "%s has no teleop-table markers\n", update.c_str());
      return 1;
    }
    doc.replace(b + begin.size(), e - b - begin.size(), table);
    std::ofstream(update) << doc;
  }
  return 0;
}
