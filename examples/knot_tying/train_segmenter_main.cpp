// fulcrum-train-segmenter: trains the boundary scorer (skill/boundary_scorer.hpp) on a JIGSAWS task
// folder and writes its parameter file; prints the leave-one-subject-out figures of the same
// training settings first. The shipped data/skill/jigsaws_boundary_scorer.json is this program's
// output on JIGSAWS knot tying, subjects B–E:
//
//   fulcrum-train-segmenter ../shared/data/jigsaws/Knot_Tying --out data/skill/jigsaws_boundary_scorer.json
//   fulcrum-train-segmenter DIR --check FILE   (exit 1 unless FILE's parameters come out again: the same
//                                               choices, the rest to 1e-12 relative)
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include <fulcrum/skill.hpp>

namespace {

void usage() {
  std::printf(
      "usage: fulcrum-train-segmenter DIR [--out FILE] [--check FILE] [--no-loso]\n"
      "  DIR           a JIGSAWS task folder (kinematics/AllGestures/ and transcriptions/)\n"
      "  --out FILE    write the parameter file (default: print it)\n"
      "  --check FILE  exit 1 unless training gives FILE's parameters again (the same choices,\n"
      "                the rest to 1e-12 relative: Eigen's products block by cache size)\n"
      "  --no-loso     skip the leave-one-subject-out evaluation\n");
}

}  // namespace

int main(int argc, char** argv) {
  std::string dir, out_file, check_file;
  bool loso = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      usage();
      return 0;
    } else if (a == "--out" && i + 1 < argc) {
      out_file = argv[++i];
    } else if (a == "--check" && i + 1 < argc) {
      check_file = argv[++i];
    } else if (a == "--no-loso") {
      loso = false;
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "fulcrum-train-segmenter: unknown option or missing value '%s'\n", a.c_str());
      usage();
      return 2;
    } else if (dir.empty()) {
      dir = a;
    } else {
      usage();
      return 2;
    }
  }
  if (dir.empty()) {
    usage();
    return 2;
  }
  try {
    const std::vector<fulcrum::skill::LabelledTrial> trials = fulcrum::skill::loadJigsawsTrials(dir);
    if (trials.empty()) throw fulcrum::InvalidInput(dir, "holds no labelled trial");
    std::fprintf(stderr, "fulcrum-train-segmenter: %zu trials from %s\n", trials.size(), dir.c_str());
    const fulcrum::skill::BoundaryTrainingOptions options;
    nlohmann::json loso_json;
    if (loso) {
      const fulcrum::skill::LosoResult r = fulcrum::skill::evaluateLoso(trials, options);
      for (const fulcrum::skill::LosoResult::Fold& f : r.folds) {
        std::fprintf(stderr,
                     "  held out %s: threshold %.2f, separation %.1f s: F1 %.3f at ±0.5 s, %.3f at ±1 s "
                     "(gripper only %.3f / %.3f)\n",
                     f.subject.c_str(), f.threshold, f.min_separation, f.at_half.score().f1,
                     f.at_one.score().f1, f.gripper_half.score().f1, f.gripper_one.score().f1);
        loso_json["subjects"][f.subject] = {{"f1_0.5", f.at_half.score().f1},
                                            {"f1_1.0", f.at_one.score().f1},
                                            {"gripper_f1_0.5", f.gripper_half.score().f1},
                                            {"gripper_f1_1.0", f.gripper_one.score().f1}};
      }
      loso_json["micro"] = {{"f1_0.5", r.pooled(0).score().f1},
                            {"f1_1.0", r.pooled(1).score().f1},
                            {"gripper_f1_0.5", r.pooled(2).score().f1},
                            {"gripper_f1_1.0", r.pooled(3).score().f1}};
      std::fprintf(stderr, "  LOSO micro F1 %.3f at ±0.5 s, %.3f at ±1 s (gripper only %.3f / %.3f)\n",
                   r.pooled(0).score().f1, r.pooled(1).score().f1, r.pooled(2).score().f1,
                   r.pooled(3).score().f1);
    }
    fulcrum::skill::BoundaryScorer s = fulcrum::skill::trainBoundaryScorer(trials, options);
    s.trained_on =
        "JIGSAWS " + std::filesystem::path(dir).lexically_normal().filename().string() + ": " + s.trained_on;
    nlohmann::json j = fulcrum::skill::toJson(s);
    if (loso) j["loso"] = loso_json;
    if (!check_file.empty()) {
      const fulcrum::skill::BoundaryScorer c = fulcrum::skill::loadBoundaryScorer(check_file);
      const fulcrum::skill::ScorerDifference d = fulcrum::skill::compareScorers(c, s);
      const bool same = d.within(1e-12);
      std::fprintf(stderr, "fulcrum-train-segmenter: %s %s (choices %s, largest relative difference %.1e)\n", check_file.c_str(),
                   same ? "reproduced" : "DIFFERS from the trained parameters", d.same_choices ? "equal" : "differ", d.max_relative);
      return same ? 0 : 1;
    }
    const std::string text = j.dump(1) + "\n";
    if (out_file.empty()) {
      std::fputs(text.c_str(), stdout);
    } else {
      std::ofstream o(out_file);
      if (!(o << text)) throw fulcrum::InvalidInput(out_file, "cannot be written");
      std::fprintf(stderr, "fulcrum-train-segmenter: wrote %s\n", out_file.c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fulcrum-train-segmenter: %s\n", e.what());
    return 2;
  }
  return 0;
}
