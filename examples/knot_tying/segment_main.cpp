// fulcrum-segment: gesture boundaries of JIGSAWS recordings, as JSON (frame numbers, 1-based), and
// with transcriptions the boundary precision / recall / F1 at ±0.5 s and ±1 s, next to the
// gripper-events-only baseline. By default the boundaries come from the learned boundary scorer
// (skill/boundary_scorer.hpp) of the shipped parameter file; `--events` uses the paper's events
// (dwells and gripper) alone.
//
//   fulcrum-segment KINEMATICS.txt [TRANSCRIPTION.txt] [options]
//   fulcrum-segment --jigsaws DIR [--loso] [--out FILE] [options]
//   fulcrum-segment --write-synthetic DIR [--seed N]   (a synthetic trial in the JIGSAWS format)
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <fulcrum/io.hpp>
#include <fulcrum/skill.hpp>
#include <fulcrum/sim/synthetic.hpp>

#ifndef FULCRUM_SEGMENTER_MODEL
#define FULCRUM_SEGMENTER_MODEL "data/skill/jigsaws_boundary_scorer.json"
#endif

namespace {

namespace skill = fulcrum::skill;
namespace sim = fulcrum::sim;
using fulcrum::InvalidInput;
using nlohmann::json;

void usage() {
  std::printf(
      "usage: fulcrum-segment KINEMATICS.txt [TRANSCRIPTION.txt] [options]\n"
      "       fulcrum-segment --jigsaws DIR [--loso] [--out FILE] [options]\n"
      "       fulcrum-segment --write-synthetic DIR [--seed N]\n"
      "  --jigsaws DIR     every trial of a JIGSAWS task folder (kinematics/AllGestures/ and\n"
      "                    transcriptions/) with per-trial, per-subject and micro-averaged scores\n"
      "  --model FILE      boundary scorer parameter file (default: the shipped\n"
      "                    %s)\n"
      "  --loso            with --jigsaws: leave-one-subject-out, a scorer trained on the other\n"
      "                    subjects of DIR for each subject, instead of the parameter file\n"
      "  --events          the paper's events (dwells, gripper) instead of the learned scorer\n"
      "  --gripper-only    boundaries from gripper events only (the baseline)\n"
      "  --rate HZ         frames per second (30)\n"
      "  --merge S         --events: candidates closer than S form one boundary (0.5)\n"
      "  --min-gesture S   --events: shortest gesture (0.8)\n"
      "  --min-f1 F        exit 1 unless the (micro) F1 at ±1 s reaches F (needs transcriptions)\n"
      "  --out FILE        write the JSON there instead of to stdout\n"
      "prints JSON: detected boundaries (1-based frames) and, with transcriptions, precision / recall /\n"
      "F1 at ±0.5 s and ±1 s against the starts of the labelled gestures (the first excluded), a\n"
      "one-to-one matching; progress per trial on stderr\n",
      FULCRUM_SEGMENTER_MODEL);
}

// A finite number, the whole argument, or InvalidInput naming the option.
double number(const std::string& option, const char* text) {
  const std::string s = text;
  double v = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v))
    throw InvalidInput(option, "expects a number, found '" + s.substr(0, 40) + "'");
  return v;
}

json scoreJson(const skill::BoundaryScore& s) {
  return {{"precision", s.precision}, {"recall", s.recall}, {"f1", s.f1}};
}

json countsJson(const skill::BoundaryCounts& c) {
  json j = scoreJson(c.score());
  j["matched"] = c.matched;
  j["detected"] = c.detected;
  j["truth"] = c.truth;
  return j;
}

enum class Method { kScorer, kEvents, kGripper };

struct Settings {
  Method method = Method::kScorer;
  skill::GestureOptions events;
  std::string model = FULCRUM_SEGMENTER_MODEL;
  double rate = 30.0;
};

std::vector<skill::GestureBoundary> segment(const fulcrum::io::Demonstration& demo, const Settings& s,
                                            const skill::BoundaryScorer* scorer) {
  if (s.method == Method::kScorer) return skill::segmentWithScorer(demo, *scorer);
  skill::GestureOptions o = s.events;
  if (s.method == Method::kGripper) o.use_dwells = false;
  return skill::segmentGestures(demo, o);
}

std::vector<double> times(const std::vector<skill::GestureBoundary>& b) {
  std::vector<double> t;
  for (const skill::GestureBoundary& x : b) t.push_back(x.time);
  return t;
}

json frames(const std::vector<skill::GestureBoundary>& b) {
  json f = json::array();
  for (const skill::GestureBoundary& x : b) f.push_back(x.sample + 1);
  return f;
}

const char* methodName(Method m) {
  return m == Method::kScorer ? "boundary scorer" : m == Method::kEvents ? "events" : "gripper only";
}

// Every trial of a JIGSAWS folder. Returns the micro F1 at ±1 s.
double runFolder(const std::string& dir, const Settings& s, bool loso, json& out) {
  // A trial whose files do not read is reported and left out, so one bad file does not end the run.
  std::vector<skill::LabelledTrial> trials;
  json skipped = json::array();
  for (const fulcrum::io::JigsawsTrialFiles& f : fulcrum::io::findJigsawsTrials(dir)) {
    try {
      trials.push_back(skill::loadJigsawsTrial(f, s.rate));
    } catch (const InvalidInput& e) {
      std::fprintf(stderr, "fulcrum-segment: %s left out: %s\n", f.name.c_str(), e.what());
      skipped.push_back({{"name", f.name}, {"reason", e.what()}});
    }
  }
  if (trials.empty())
    throw InvalidInput(dir, "holds no readable trial with both a kinematics file and a transcription");
  std::map<std::string, skill::BoundaryScorer> scorers;  // per held-out subject (LOSO) or one ("")
  if (s.method == Method::kScorer) {
    if (loso) {
      for (const skill::LabelledTrial& t : trials) {
        if (scorers.count(t.subject)) continue;
        std::vector<skill::LabelledTrial> train;
        for (const skill::LabelledTrial& u : trials)
          if (u.subject != t.subject) train.push_back(u);
        if (train.empty()) throw InvalidInput(dir, "--loso needs trials of at least two subjects");
        scorers[t.subject] = skill::trainBoundaryScorer(train);
      }
    } else {
      scorers[""] = skill::loadBoundaryScorer(s.model);
    }
  }
  out["folder"] = dir;
  out["method"] = methodName(s.method);
  if (s.method == Method::kScorer) out["model"] = loso ? json("leave-one-subject-out") : json(s.model);
  out["rate"] = s.rate;
  out["trials"] = json::array();
  out["skipped"] = skipped;
  skill::BoundaryCounts ours[2], grip[2];
  std::map<std::string, std::array<skill::BoundaryCounts, 4>> per_subject;
  std::size_t k = 0;
  for (const skill::LabelledTrial& t : trials) {
    const skill::BoundaryScorer* scorer =
        s.method == Method::kScorer ? &scorers.at(loso ? t.subject : std::string()) : nullptr;
    const std::vector<skill::GestureBoundary> b = segment(t.demo, s, scorer);
    const std::vector<double> det = times(b), base = skill::gripperBaseline(t.demo);
    const skill::BoundaryCounts c[4] = {
        skill::countBoundaries(det, t.boundaries, 0.5), skill::countBoundaries(det, t.boundaries, 1.0),
        skill::countBoundaries(base, t.boundaries, 0.5), skill::countBoundaries(base, t.boundaries, 1.0)};
    ours[0] += c[0], ours[1] += c[1], grip[0] += c[2], grip[1] += c[3];
    auto& ps = per_subject[t.subject];
    for (int i = 0; i < 4; ++i) ps[static_cast<std::size_t>(i)] += c[i];
    out["trials"].push_back({{"name", t.name},
                             {"subject", t.subject},
                             {"frames", t.demo.arms.front().size()},
                             {"boundaries", frames(b)},
                             {"truth", t.boundaries.size()},
                             {"score", {{"0.5", countsJson(c[0])}, {"1.0", countsJson(c[1])}}},
                             {"gripper_only", {{"0.5", countsJson(c[2])}, {"1.0", countsJson(c[3])}}}});
    std::fprintf(stderr,
                 "fulcrum-segment: [%zu/%zu] %s: %zu boundaries for %zu labelled, F1 %.3f / %.3f (gripper "
                 "only %.3f / %.3f)\n",
                 ++k, trials.size(), t.name.c_str(), b.size(), t.boundaries.size(), c[0].score().f1,
                 c[1].score().f1, c[2].score().f1, c[3].score().f1);
  }
  json subjects = json::object();
  for (const auto& [name, c] : per_subject)
    subjects[name] = {{"score", {{"0.5", countsJson(c[0])}, {"1.0", countsJson(c[1])}}},
                      {"gripper_only", {{"0.5", countsJson(c[2])}, {"1.0", countsJson(c[3])}}}};
  out["subjects"] = subjects;
  out["micro"] = {{"score", {{"0.5", countsJson(ours[0])}, {"1.0", countsJson(ours[1])}}},
                  {"gripper_only", {{"0.5", countsJson(grip[0])}, {"1.0", countsJson(grip[1])}}}};
  std::fprintf(
      stderr,
      "fulcrum-segment: %zu trials, micro F1 %.3f at ±0.5 s, %.3f at ±1 s (gripper only %.3f / %.3f)\n",
      trials.size(), ours[0].score().f1, ours[1].score().f1, grip[0].score().f1, grip[1].score().f1);
  return ours[1].score().f1;
}

// One kinematics file, optionally with its transcription. Returns the F1 at ±1 s, or -1.
double runFile(const std::vector<std::string>& files, const Settings& s, json& out) {
  std::ifstream kin(files[0]);
  if (!kin) throw InvalidInput(files[0], "cannot open file");
  const fulcrum::io::JigsawsKinematics k = fulcrum::io::readJigsawsKinematics(kin, files[0], s.rate);
  const fulcrum::io::Demonstration slaves = k.slaves();
  skill::BoundaryScorer scorer;
  if (s.method == Method::kScorer) scorer = skill::loadBoundaryScorer(s.model);
  const std::vector<skill::GestureBoundary> b = segment(slaves, s, &scorer);
  out["file"] = files[0];
  out["method"] = methodName(s.method);
  out["frames"] = k.frames();
  out["rate"] = s.rate;
  out["boundaries"] = frames(b);
  if (files.size() < 2) return -1.0;
  std::ifstream tr(files[1]);
  if (!tr) throw InvalidInput(files[1], "cannot open file");
  const std::vector<fulcrum::io::JigsawsGesture> g = fulcrum::io::readJigsawsTranscription(
      tr, files[1], fulcrum::io::jigsawsTaskOf(std::filesystem::path(files[1]).stem().string()));
  std::vector<double> truth;
  for (std::size_t i = 1; i < g.size(); ++i) truth.push_back(static_cast<double>(g[i].start - 1) / s.rate);
  const std::vector<double> det = times(b), base = skill::gripperBaseline(slaves);
  const skill::BoundaryScore s05 = skill::scoreBoundaries(det, truth, 0.5),
                             s10 = skill::scoreBoundaries(det, truth, 1.0);
  out["gestures"] = g.size();
  out["score"] = {{"0.5", scoreJson(s05)}, {"1.0", scoreJson(s10)}};
  out["gripper_only"] = {{"0.5", scoreJson(skill::scoreBoundaries(base, truth, 0.5))},
                         {"1.0", scoreJson(skill::scoreBoundaries(base, truth, 1.0))}};
  return s10.f1;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> files;
  std::string synthetic_dir, folder, out_file;
  double min_f1 = -1.0;
  unsigned long seed = 1;
  bool loso = false;
  Settings settings;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      const bool has_value = i + 1 < argc;
      const auto value = [&]() -> const char* {
        if (!has_value) throw InvalidInput(a, "needs a value");
        return argv[++i];
      };
      if (a == "--help" || a == "-h") {
        usage();
        return 0;
      } else if (a == "--rate") {
        settings.rate = number(a, value());
        if (!(settings.rate > 0.0)) throw InvalidInput(a, "must be positive");
      } else if (a == "--merge") {
        settings.events.merge = number(a, value());
      } else if (a == "--min-gesture") {
        settings.events.min_gesture = number(a, value());
      } else if (a == "--min-f1") {
        min_f1 = number(a, value());
      } else if (a == "--seed") {
        const double v = number(a, value());
        if (v < 0.0 || v != std::floor(v) || v > 4e9) throw InvalidInput(a, "must be a whole number ≥ 0");
        seed = static_cast<unsigned long>(v);
      } else if (a == "--write-synthetic") {
        synthetic_dir = value();
      } else if (a == "--jigsaws") {
        folder = value();
      } else if (a == "--model") {
        settings.model = value();
      } else if (a == "--out") {
        out_file = value();
      } else if (a == "--loso") {
        loso = true;
      } else if (a == "--events") {
        settings.method = Method::kEvents;
      } else if (a == "--gripper-only") {
        settings.method = Method::kGripper;
      } else if (!a.empty() && a[0] == '-') {
        std::fprintf(stderr, "fulcrum-segment: unknown option '%s'\n", a.c_str());
        usage();
        return 2;
      } else {
        files.push_back(a);
      }
    }
  } catch (const InvalidInput& e) {
    std::fprintf(stderr, "fulcrum-segment: %s\n", e.what());
    return 2;
  }
  try {
    if (!synthetic_dir.empty()) {
      sim::SyntheticOptions o;
      o.rate = 30.0;
      o.noise = 0.3e-3;
      o.seed = seed;
      const sim::SyntheticDemonstration d = sim::makeSyntheticDemonstration(o);
      std::filesystem::create_directories(synthetic_dir);
      std::ofstream k(synthetic_dir + "/Synthetic_S001.txt"),
          t(synthetic_dir + "/Synthetic_S001.transcription.txt");
      fulcrum::io::writeJigsawsKinematics(k, d.demo);
      fulcrum::io::writeJigsawsTranscription(t, sim::syntheticTranscription(d));
      std::printf("wrote %s/Synthetic_S001.txt and its transcription (%zu frames at 30 Hz)\n",
                  synthetic_dir.c_str(), d.demo.arms.front().size());
      return 0;
    }
    json out;
    double f1_at_1s = -1.0;
    if (!folder.empty()) {
      if (!files.empty()) throw InvalidInput("--jigsaws", "takes no kinematics file besides the folder");
      f1_at_1s = runFolder(folder, settings, loso, out);
    } else {
      if (loso) throw InvalidInput("--loso", "needs --jigsaws DIR");
      if (files.empty() || files.size() > 2) {
        usage();
        return 2;
      }
      f1_at_1s = runFile(files, settings, out);
    }
    const std::string text = out.dump(2) + "\n";
    if (out_file.empty()) {
      std::fputs(text.c_str(), stdout);
    } else {
      std::ofstream o(out_file);
      if (!(o << text)) throw InvalidInput(out_file, "cannot be written");
    }
    if (min_f1 >= 0.0) {
      if (f1_at_1s < 0.0) throw InvalidInput("--min-f1", "needs a transcription");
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
