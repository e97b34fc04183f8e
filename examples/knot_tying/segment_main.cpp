// fulcrum-segment: gesture boundaries of a JIGSAWS kinematics file, as JSON (frame numbers, 1-based),
// and with a transcription the boundary precision / recall / F1 at ±0.5 s and ±1 s, next to a
// gripper-events-only baseline.
//
//   fulcrum-segment KINEMATICS.txt [TRANSCRIPTION.txt] [--rate HZ] [--merge S] [--min-gesture S]
//                   [--gripper-only] [--min-f1 F]
//   fulcrum-segment --write-synthetic DIR [--seed N]   (a synthetic trial in the JIGSAWS format)
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <fulcrum/io.hpp>
#include <fulcrum/skill.hpp>

namespace {

using fulcrum::skill::BoundaryScore;
using fulcrum::skill::GestureBoundary;

void usage() {
  std::printf(
      "usage: fulcrum-segment KINEMATICS.txt [TRANSCRIPTION.txt] [options]\n"
      "       fulcrum-segment --write-synthetic DIR [--seed N]\n"
      "  --rate HZ         frames per second (30)\n"
      "  --merge S         candidates closer than S form one boundary (0.5)\n"
      "  --min-gesture S   shortest gesture (0.8)\n"
      "  --gripper-only    boundaries from gripper events only (the baseline)\n"
      "  --min-f1 F        exit 1 unless the F1 at ±1 s reaches F (needs a transcription)\n"
      "prints JSON: detected boundaries (1-based frames) and, with a transcription, precision / recall /\n"
      "F1 at ±0.5 s and ±1 s against the starts of the labelled gestures (the first excluded)\n");
}

void printScore(const char* name, const BoundaryScore& s, bool last) {
  std::printf("    \"%s\": {\"precision\": %.4f, \"recall\": %.4f, \"f1\": %.4f}%s\n", name, s.precision,
              s.recall, s.f1, last ? "" : ",");
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> files;
  std::string synthetic_dir;
  double rate = 30.0, min_f1 = -1.0;
  unsigned long seed = 1;
  fulcrum::skill::GestureOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--help" || a == "-h") {
      usage();
      return 0;
    } else if (a == "--rate" && has_value) {
      rate = std::atof(argv[++i]);
    } else if (a == "--merge" && has_value) {
      options.merge = std::atof(argv[++i]);
    } else if (a == "--min-gesture" && has_value) {
      options.min_gesture = std::atof(argv[++i]);
    } else if (a == "--min-f1" && has_value) {
      min_f1 = std::atof(argv[++i]);
    } else if (a == "--seed" && has_value) {
      seed = std::strtoul(argv[++i], nullptr, 10);
    } else if (a == "--write-synthetic" && has_value) {
      synthetic_dir = argv[++i];
    } else if (a == "--gripper-only") {
      options.use_dwells = false;
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "fulcrum-segment: unknown option '%s'\n", a.c_str());
      usage();
      return 2;
    } else {
      files.push_back(a);
    }
  }
  try {
    if (!synthetic_dir.empty()) {
      fulcrum::skill::SyntheticOptions o;
      o.rate = 30.0;
      o.noise = 0.3e-3;
      o.seed = seed;
      const fulcrum::skill::SyntheticDemonstration d = fulcrum::skill::makeSyntheticDemonstration(o);
      std::filesystem::create_directories(synthetic_dir);
      std::ofstream k(synthetic_dir + "/Knot_Tying_S001.txt"),
          t(synthetic_dir + "/Knot_Tying_S001.transcription.txt");
      fulcrum::io::writeJigsawsKinematics(k, d.demo);
      fulcrum::io::writeJigsawsTranscription(t, fulcrum::skill::syntheticTranscription(d));
      std::printf("wrote %s/Knot_Tying_S001.txt and its transcription (%zu frames at 30 Hz)\n",
                  synthetic_dir.c_str(), d.demo.arms.front().size());
      return 0;
    }
    if (files.empty() || files.size() > 2) {
      usage();
      return 2;
    }
    std::ifstream kin(files[0]);
    if (!kin) throw fulcrum::InvalidInput(files[0], "cannot open file");
    const fulcrum::io::JigsawsKinematics k = fulcrum::io::readJigsawsKinematics(kin, files[0], rate);
    const fulcrum::io::Demonstration slaves = k.slaves();
    const std::vector<GestureBoundary> b = fulcrum::skill::segmentGestures(slaves, options);
    std::printf("{\n  \"file\": \"%s\",\n  \"frames\": %zu,\n  \"rate\": %g,\n  \"boundaries\": [",
                files[0].c_str(), k.frames(), rate);
    for (std::size_t i = 0; i < b.size(); ++i) std::printf("%s%zu", i == 0 ? "" : ", ", b[i].sample + 1);
    std::printf("]");
    double f1_at_1s = -1.0;
    if (files.size() == 2) {
      std::ifstream tr(files[1]);
      if (!tr) throw fulcrum::InvalidInput(files[1], "cannot open file");
      const std::vector<fulcrum::io::JigsawsGesture> g = fulcrum::io::readJigsawsTranscription(tr, files[1]);
      std::vector<double> truth, detected, baseline;
      for (std::size_t i = 1; i < g.size(); ++i) truth.push_back(static_cast<double>(g[i].start - 1) / rate);
      for (const GestureBoundary& x : b) detected.push_back(x.time);
      fulcrum::skill::GestureOptions grip = options;
      grip.use_dwells = false;
      for (const GestureBoundary& x : fulcrum::skill::segmentGestures(slaves, grip))
        baseline.push_back(x.time);
      std::printf(",\n  \"gestures\": %zu,\n  \"score\": {\n", g.size());
      const BoundaryScore s05 = fulcrum::skill::scoreBoundaries(detected, truth, 0.5);
      const BoundaryScore s10 = fulcrum::skill::scoreBoundaries(detected, truth, 1.0);
      printScore("0.5", s05, false);
      printScore("1.0", s10, true);
      std::printf("  },\n  \"gripper_only\": {\n");
      printScore("0.5", fulcrum::skill::scoreBoundaries(baseline, truth, 0.5), false);
      printScore("1.0", fulcrum::skill::scoreBoundaries(baseline, truth, 1.0), true);
      std::printf("  }");
      f1_at_1s = s10.f1;
    }
    std::printf("\n}\n");
    if (min_f1 >= 0.0) {
      if (f1_at_1s < 0.0) throw fulcrum::InvalidInput("--min-f1", "needs a transcription");
      if (f1_at_1s < min_f1) {
        std::fprintf(stderr, "fulcrum-segment: F1 at ±1 s %.3f is below %.3f\n", f1_at_1s, min_f1);
        return 1;
      }
    }
  } catch (const std::exception& e) {  // InvalidInput (malformed files) and file-system errors
    std::fprintf(stderr, "fulcrum-segment: %s\n", e.what());
    return 2;
  }
  return 0;
}
