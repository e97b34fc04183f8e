// fulcrum-demo: the paper's four-arm system on simulated hardware, every arm behind its MELFA MXT
// real-time link over UDP on loopback (a simulated controller per arm), the wristed instruments on
// simulated servos with cable compliance, the masters as scripted operators on simulated PHANToMs.
//
//   (a) a teleoperated incision: master → console (scaling, clutch) → UDP relay (150 ms round trip)
//       → trocar IK → MXT → controller; the tissue's force at the executed tip → relay → the master,
//       displayed with force prediction (the Smith-predictor-style compensator) and without, against
//       the undelayed run;
//   (b) knot tying learned from a recorded (synthetic) demonstration, executed autonomously on three
//       arms through their trocars and MXT links;
//   (c) visual guidance of a needle to a laser dot with the stereo endoscope (calibration from the
//       ROS camera_info files in examples/config), PBVS then IBVS, then the circular piercing.
//
//   fulcrum-demo [--out DIR] [--part a|b|c|all] [--quick] [--no-figures] [--seed N] [--jigsaws DIR] [--trial
//   NAME] [--help]
//
// Prints a report (per part: what ran, its figures with units) and writes CSV and PNG figures
// (scripts/plot_demo.py, Debian's /usr/bin/python3) to the output folder. Exit status 0 when every
// part ran and met its checks.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>

#include <fulcrum/core.hpp>

#include "demo_parts.hpp"

using fulcrum::examples::system::Clock;
using fulcrum::examples::system::Options;
using fulcrum::examples::system::secondsSince;

namespace {

void usage() {
  std::printf(
      "usage: fulcrum-demo [--out DIR] [--part a|b|c|all] [--quick] [--no-figures] [--seed N]\n"
      "                    [--jigsaws DIR] [--trial NAME]\n"
      "  the four-arm system on simulated hardware over UDP loopback (MELFA MXT per arm):\n"
      "  (a) teleoperated incision, 150 ms round trip, force prediction on/off vs undelayed\n"
      "  (b) knot tying learned from a demonstration, executed on three arms\n"
      "  (c) stereo visual guidance of a needle to a laser dot (PBVS then IBVS), then the piercing\n"
      "  --out DIR     output folder for CSV and PNG figures (default out/demo)\n"
      "  --part P      run one part (default all)\n"
      "  --quick       shorter runs (the CTest configuration)\n"
      "  --no-figures  skip the figures (scripts/plot_demo.py, /usr/bin/python3 with matplotlib)\n"
      "  --seed N      seed of the demonstration and the vision task (default 1)\n"
      "  --jigsaws DIR (b) the JIGSAWS knot-tying folder learned from (default "
      "../shared/data/jigsaws/Knot_Tying\n"
      "                beside the checkout; skipped with a note when absent)\n"
      "  --trial NAME  (b) the real trial executed on the MXT arms (default: the first executable)\n");
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool v = i + 1 < argc;
    if (a == "--help" || a == "-h") {
      usage();
      return 0;
    } else if (a == "--out" && v) {
      o.out = argv[++i];
    } else if (a == "--part" && v) {
      o.part = argv[++i];
    } else if (a == "--jigsaws" && v) {
      o.jigsaws = argv[++i];
    } else if (a == "--trial" && v) {
      o.trial = argv[++i];
    } else if (a == "--quick") {
      o.quick = true;
    } else if (a == "--no-figures") {
      o.figures = false;
    } else if (a == "--seed" && v) {
      o.seed = static_cast<unsigned>(std::strtoul(argv[++i], nullptr, 10));
    } else {
      std::fprintf(stderr, "fulcrum-demo: unknown option '%s' (see --help)\n", a.c_str());
      return 2;
    }
  }
  if (o.part != "a" && o.part != "b" && o.part != "c" && o.part != "all") {
    std::fprintf(stderr, "fulcrum-demo: --part must be a, b, c or all\n");
    return 2;
  }
  try {
    std::filesystem::create_directories(o.out);
    std::printf("fulcrum-demo: the four-arm system on simulated hardware (output: %s)\n", o.out.c_str());
    std::string report;
    bool ok = true;
    const Clock::time_point t0 = Clock::now();
    for (const char* p : {"a", "b", "c"}) {
      if (o.part != "all" && o.part != p) continue;
      const Clock::time_point tp = Clock::now();
      namespace sys = fulcrum::examples::system;
      const bool r = p[0] == 'a'   ? sys::partA(o, report)
                     : p[0] == 'b' ? sys::partB(o, report)
                                   : sys::partC(o, report);
      char line[120];
      std::snprintf(line, sizeof line, "    part %s: %s in %.1f s\n", p, r ? "done" : "FAILED",
                    secondsSince(tp));
      report += line;
      ok = ok && r;
    }
    std::printf("\nreport\n%s", report.c_str());
    std::printf("total %.1f s\n", secondsSince(t0));
    if (o.figures) {
      const std::string cmd = "/usr/bin/python3 " FULCRUM_SOURCE_DIR "/scripts/plot_demo.py '" + o.out + "'";
      std::fflush(stdout);
      if (std::system(cmd.c_str()) != 0) {
        std::printf("figures not drawn: '%s' failed (python3-matplotlib missing?)\n", cmd.c_str());
      }
    }
    return ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fulcrum-demo: %s\n", e.what());
    return 2;
  }
}
