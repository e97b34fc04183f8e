/// @file
/// The knowledge base of [Paper] §3.1.1: a general part (the executors — which trajectory primitive
/// carries out each tasklet kind — and their time scaling limits) and a task-specific part (the task
/// definition and the parameters extracted from a demonstration, stored relative to an object of the
/// environment, so that they follow the object into a new environment). `learn` builds one from a
/// demonstration; `toJson` / `parseKnowledgeBase` save and load it as a versioned JSON file whose
/// numbers round-trip bit for bit. Setup-time code.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/report.hpp"
#include "fulcrum/io/demonstration.hpp"
#include "fulcrum/io/json.hpp"
#include "fulcrum/io/pose_json.hpp"
#include "fulcrum/skill/extraction.hpp"
#include "fulcrum/skill/segmenter.hpp"
#include "fulcrum/task/task.hpp"
#include "fulcrum/task/task_file.hpp"
#include "fulcrum/trajectory/linear_motion.hpp"

namespace fulcrum::skill {

/// The highest sampling rate a knowledge base may ask for [Hz].
inline constexpr double kMaxRate = 1e5;
/// The longest duration (primitive, hold, blend) a knowledge base may hold [s].
inline constexpr double kMaxDuration = 1e5;

/// An environment: named object poses (world ← object) and spherical obstacles.
struct Environment {
  std::map<std::string, Eigen::Isometry3d> objects;  ///< e.g. "site" → its pose
  /// A sphere the instruments must keep out of (world coordinates).
  struct Sphere {
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< [m]
    double radius = 0.0;                               ///< [m]
  };
  std::vector<Sphere> obstacles;  ///< obstacles (2D primitives are re-targeted around them)
};

/// The general part: how every tasklet kind is executed.
struct GeneralKnowledge {
  /// Limits of every primitive's time scaling (rest-to-rest, jerk-limited).
  trajectory::CartesianLimits<double> limits{0.1, 0.5, 5.0, 1.0, 5.0, 50.0};
  double force_factor = 1.5;         ///< force tasklets stop at this × the demonstrated peak force
  double min_force_threshold = 0.5;  ///< … but never below this [N]
  double rate = 1000.0;              ///< instantiated trajectories are sampled at this [Hz]
  double blend = 0.2;                ///< joins between tasklets are blended over this [s]
  /// Every tasklet ends with a hold of this length, in which the gripper moves to the next tasklet's
  /// state (the demonstrations' dwells) [s].
  double hold = 0.3;
};

/// A knowledge base.
struct KnowledgeBase {
  GeneralKnowledge general;           ///< executors and time scaling
  task::Task task;                    ///< the task definition
  std::string anchor = "site";        ///< the environment object the parameters are relative to
  std::vector<Primitive> primitives;  ///< per tasklet, in the anchor's coordinates
};

/// Result of `learn`.
struct LearnResult {
  core::Report report;              ///< `kOk`: the demonstration was accepted and every primitive extracted; else why not
  SegmentationResult segmentation;  ///< the automaton's output
  ExtractionResult extraction;      ///< the extraction's output (world coordinates)
  KnowledgeBase knowledge;          ///< when ok
};

/// The last step of learning: a rejected extraction becomes the result's reason; an accepted one
/// becomes the knowledge base, its primitives stored relative to the anchor. Shared by `learn` and
/// `learnGestures`.
/// @param r the result, with its extraction
/// @param task the task learnt
/// @param anchor the anchor's name
/// @param anchor_pose world ← anchor in the demonstration's environment
/// @param general the executors' settings stored with the result
inline void storeKnowledge(LearnResult& r, const task::Task& task, const std::string& anchor,
                           const Eigen::Isometry3d& anchor_pose, const GeneralKnowledge& general) {
  if (!r.extraction.report.ok()) {
    r.report = core::Report::failure(r.extraction.report.status, "extraction rejected " + r.extraction.rejections.front());
    return;
  }
  r.knowledge.general = general;
  r.knowledge.task = task;
  r.knowledge.anchor = anchor;
  const Eigen::Isometry3d to_anchor = anchor_pose.inverse();
  for (const Primitive& p : r.extraction.primitives)
    r.knowledge.primitives.push_back(p.transformed(to_anchor));
  r.report = core::Report::success();
}

/// Learns a task from a demonstration: segmentation by the task's automaton, extraction per kind,
/// and the parameters stored relative to `anchor` of the demonstration's environment.
/// @param task the task definition
/// @param demo the demonstration (one arm per track)
/// @param environment the demonstration's environment (must contain `anchor`)
/// @param anchor the object the parameters are relative to
/// @param segmenter thresholds of the automaton
/// @param extraction fits and thresholds
/// @param general the executors' settings stored with the result
/// @throws InvalidInput for an invalid task or a missing anchor (a rejected demonstration is reported
///         in the result, not thrown)
[[nodiscard]] inline LearnResult learn(const task::Task& task, const io::Demonstration& demo,
                                       const Environment& environment, const std::string& anchor = "site",
                                       const SegmenterOptions& segmenter = {},
                                       const ExtractionOptions& extraction = {},
                                       const GeneralKnowledge& general = {}) {
  const auto a = environment.objects.find(anchor);
  if (a == environment.objects.end())
    throw InvalidInput("anchor '" + anchor + "'", "is not an object of the environment");
  LearnResult r;
  r.segmentation = TaskAutomaton(task).run(demo, segmenter);
  if (!r.segmentation.report.ok()) {
    r.report = core::Report::failure(r.segmentation.report.status, "demonstration rejected: " + r.segmentation.report.reason);
    return r;
  }
  r.extraction = extractPrimitives(demo, r.segmentation, task, extraction);
  storeKnowledge(r, task, anchor, a->second, general);
  return r;
}

namespace detail {

inline nlohmann::json vec(const Eigen::Vector3d& v) {
  return nlohmann::json::array({v.x(), v.y(), v.z()});
}
inline nlohmann::json mat(const Eigen::Matrix3d& m) {
  nlohmann::json j = nlohmann::json::array();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) j.push_back(m(r, c));
  return j;
}

/// Reads KB fields with errors that name the file, the position and the field's path.
class KbReader {
 public:
  explicit KbReader(const io::JsonDocument& doc) : doc_(doc) {}
  [[noreturn]] void fail(const io::Json& at, const std::string& path, const std::string& why) const {
    doc_.fail(at, path, why);
  }
  const io::Json& at(const io::Json& j, const char* key, const std::string& path) const {
    return doc_.at(j, key, path);
  }
  double number(const io::Json& j, const std::string& path) const { return doc_.number(j, path); }
  double number(const io::Json& j, const std::string& path, double lo, double hi) const {
    return doc_.number(j, path, lo, hi);
  }
  std::string string(const io::Json& j, const std::string& path) const { return doc_.string(j, path); }
  Eigen::Vector3d vec(const io::Json& j, const std::string& path) const {
    if (!j.is_array() || j.size() != 3) fail(j, path, "expected 3 numbers");
    return {number(j[0], path + "[0]"), number(j[1], path + "[1]"), number(j[2], path + "[2]")};
  }
  Eigen::Matrix3d mat(const io::Json& j, const std::string& path) const {
    if (!j.is_array() || j.size() != 9) fail(j, path, "expected 9 numbers (row by row)");
    Eigen::Matrix3d m;
    for (int k = 0; k < 9; ++k)
      m(k / 3, k % 3) = number(j[static_cast<std::size_t>(k)], path + "[" + std::to_string(k) + "]");
    return m;
  }
  Eigen::Isometry3d pose(const io::Json& j, const std::string& path) const { return io::readPose(doc_, j, path); }

 private:
  const io::JsonDocument& doc_;
};

}  // namespace detail

/// The knowledge base as JSON text (format "fulcrum-knowledge", version 1); every number is written
/// in its shortest round-trip form, so `parseKnowledgeBase` restores it bit for bit.
/// @param kb the knowledge base
[[nodiscard]] inline std::string toJson(const KnowledgeBase& kb) {
  const GeneralKnowledge& g = kb.general;
  const auto lim = [](double v) { return std::isinf(v) ? nlohmann::json("inf") : nlohmann::json(v); };
  nlohmann::json general = {{"executors",
                             {{"linear", "trajectory::LinearMotion"},
                              {"2d", "trajectory::PlanarSplineMotion"},
                              {"force", "trajectory::ForceRestrictedMotion"},
                              {"sync", "trajectory::SynchronizedMotion"}}},
                            {"limits",
                             {{"linear_velocity", lim(g.limits.linear_velocity)},
                              {"linear_acceleration", lim(g.limits.linear_acceleration)},
                              {"linear_jerk", lim(g.limits.linear_jerk)},
                              {"angular_velocity", lim(g.limits.angular_velocity)},
                              {"angular_acceleration", lim(g.limits.angular_acceleration)},
                              {"angular_jerk", lim(g.limits.angular_jerk)}}},
                            {"force_factor", g.force_factor},
                            {"min_force_threshold", g.min_force_threshold},
                            {"rate", g.rate},
                            {"blend", g.blend},
                            {"hold", g.hold}};
  nlohmann::json prims = nlohmann::json::array();
  for (const Primitive& p : kb.primitives) {
    nlohmann::json j = {{"tasklet", p.tasklet},
                        {"track", p.track},
                        {"kind", task::toString(p.kind)},
                        {"duration", p.duration},
                        {"gripper", p.gripper_closed ? "closed" : "open"},
                        {"start", io::poseJson(p.start, io::PoseRotation::kMatrix)},
                        {"end", io::poseJson(p.end, io::PoseRotation::kMatrix)},
                        {"fit_rms", p.fit_rms}};
    if (p.kind == task::TaskletKind::kPlanar) {
      nlohmann::json w = nlohmann::json::array();
      for (const Eigen::Vector3d& q : p.waypoints) w.push_back(detail::vec(q));
      j["waypoints"] = w;
      j["plane"] = {{"origin", detail::vec(p.plane.origin)},
                    {"x", detail::vec(p.plane.x)},
                    {"y", detail::vec(p.plane.y)}};
    }
    if (p.kind == task::TaskletKind::kForceRestricted) j["max_force"] = detail::vec(p.max_force);
    if (p.kind == task::TaskletKind::kSynchronized) {
      j["reference"] = p.reference;
      j["map"] = {{"A", detail::mat(p.map.A)}, {"t", detail::vec(p.map.t)}};
    }
    prims.push_back(j);
  }
  return nlohmann::json{{"format", "fulcrum-knowledge"},
                        {"version", 1},
                        {"general", general},
                        {"task", nlohmann::json::parse(task::toJson(kb.task))},
                        {"anchor", kb.anchor},
                        {"primitives", prims}}
             .dump(1) +
         "\n";
}

/// Reads a knowledge base from JSON text.
/// @param text the file's content
/// @param source the file name, for messages
/// Time and memory are linear in the text; no exception but `InvalidInput` escapes.
/// @throws InvalidInput naming "file:line:column: field.path": malformed JSON (`io::JsonDocument`:
///         syntax, nesting, overflowing numbers, duplicate keys), another format or version, missing
///         or mistyped fields, non-finite numbers, values out of range (limits > 0, only the jerks
///         may be "inf"; force_factor in [1e-3, 1e3]; min_force_threshold in [0, 1e4] N; rate in
///         [1, `kMaxRate`] Hz; blend, hold in [0, `kMaxDuration`] s; primitive durations in
///         (0, `kMaxDuration`] s; fit_rms in [0, 1e3]), non-rotations, plane axes that are not
///         orthonormal, an invalid task (`task::parseTask`), primitives that name no tasklet of the
///         task or are missing for one
[[nodiscard]] inline KnowledgeBase parseKnowledgeBase(const std::string& text,
                                                      const std::string& source = "<string>") {
  const io::JsonDocument document(text, source);
  const io::Json& doc = document.root();
  const detail::KbReader rd(document);
  const io::Json* format = io::JsonDocument::find(doc, "format");
  if (format == nullptr || *format != "fulcrum-knowledge")
    rd.fail(format != nullptr ? *format : doc, "format", "expected \"fulcrum-knowledge\"");
  const io::Json* version = io::JsonDocument::find(doc, "version");
  if (version == nullptr || !version->is_number_integer() || version->get<std::int64_t>() != 1)
    rd.fail(version != nullptr ? *version : doc, "version", "expected 1 (this reader's version)");
  KnowledgeBase kb;
  const io::Json& g = rd.at(doc, "general", "");
  const io::Json& l = rd.at(g, "limits", "general");
  // Velocity and acceleration bound every primitive's duration; jerk may be "inf" (trapezoidal).
  const auto lim = [&](const char* k, bool may_be_inf) {
    const io::Json& j = rd.at(l, k, "general.limits");
    const std::string path = std::string("general.limits.") + k;
    if (may_be_inf && j == "inf") return std::numeric_limits<double>::infinity();
    if (!j.is_number())
      rd.fail(j, path, may_be_inf ? "expected a number > 0 or \"inf\"" : "expected a finite number > 0 (only the jerks may be \"inf\")");
    const double v = rd.number(j, path);
    if (!(v > 0.0)) rd.fail(j, path, may_be_inf ? "must be > 0 or \"inf\"" : "must be > 0");
    return v;
  };
  kb.general.limits = {lim("linear_velocity", false),  lim("linear_acceleration", false),
                       lim("linear_jerk", true),       lim("angular_velocity", false),
                       lim("angular_acceleration", false), lim("angular_jerk", true)};
  kb.general.force_factor =
      rd.number(rd.at(g, "force_factor", "general"), "general.force_factor", 1e-3, 1e3);
  kb.general.min_force_threshold =
      rd.number(rd.at(g, "min_force_threshold", "general"), "general.min_force_threshold", 0.0, 1e4);
  kb.general.rate = rd.number(rd.at(g, "rate", "general"), "general.rate", 1.0, kMaxRate);
  kb.general.blend = rd.number(rd.at(g, "blend", "general"), "general.blend", 0.0, kMaxDuration);
  kb.general.hold = rd.number(rd.at(g, "hold", "general"), "general.hold", 0.0, kMaxDuration);
  // The task in place (no re-serialisation): positions in messages are this file's.
  kb.task = task::parseTask(document, rd.at(doc, "task", ""));
  kb.anchor = rd.string(rd.at(doc, "anchor", ""), "anchor");
  const io::Json& prims = rd.at(doc, "primitives", "");
  if (!prims.is_array()) rd.fail(prims, "primitives", "expected an array");
  std::vector<int> primitives_of(kb.task.tasklets.size(), 0);
  std::unordered_map<std::string, int> tasklet_index;  // linear time in the primitives
  for (std::size_t i = 0; i < kb.task.tasklets.size(); ++i)
    tasklet_index.emplace(kb.task.tasklets[i].name, static_cast<int>(i));
  for (std::size_t i = 0; i < prims.size(); ++i) {
    const io::Json& j = prims[i];
    const std::string path = "primitives[" + std::to_string(i) + "]";
    Primitive p;
    const io::Json& jtasklet = rd.at(j, "tasklet", path);
    p.tasklet = rd.string(jtasklet, path + ".tasklet");
    const auto found = tasklet_index.find(p.tasklet);
    const int ti = found == tasklet_index.end() ? -1 : found->second;
    if (ti < 0) rd.fail(jtasklet, path + ".tasklet", "'" + io::excerpt(p.tasklet) + "' is no tasklet of the task");
    ++primitives_of[static_cast<std::size_t>(ti)];
    const task::Tasklet& t = kb.task.tasklets[static_cast<std::size_t>(ti)];
    p.track = rd.string(rd.at(j, "track", path), path + ".track");
    const std::string kind = rd.string(rd.at(j, "kind", path), path + ".kind");
    if (kind != task::toString(t.kind) || p.track != t.track)
      rd.fail(j, path, "kind or track differ from tasklet '" + io::excerpt(t.name) + "'");
    p.kind = t.kind;
    p.duration = rd.number(rd.at(j, "duration", path), path + ".duration", 0.0, kMaxDuration);
    if (!(p.duration > 0.0)) rd.fail(rd.at(j, "duration", path), path + ".duration", "must be > 0");
    const io::Json& jgrip = rd.at(j, "gripper", path);
    const std::string grip = rd.string(jgrip, path + ".gripper");
    if (grip != "open" && grip != "closed") rd.fail(jgrip, path + ".gripper", "expected \"open\" or \"closed\"");
    p.gripper_closed = grip == "closed";
    p.start = rd.pose(rd.at(j, "start", path), path + ".start");
    p.end = rd.pose(rd.at(j, "end", path), path + ".end");
    p.fit_rms = rd.number(rd.at(j, "fit_rms", path), path + ".fit_rms", 0.0, 1e3);
    if (p.kind == task::TaskletKind::kPlanar) {
      const io::Json& w = rd.at(j, "waypoints", path);
      if (!w.is_array() || w.size() < 2) rd.fail(w, path + ".waypoints", "expected at least 2 points");
      for (std::size_t k = 0; k < w.size(); ++k)
        p.waypoints.push_back(rd.vec(w[k], path + ".waypoints[" + std::to_string(k) + "]"));
      const io::Json& pl = rd.at(j, "plane", path);
      p.plane.origin = rd.vec(rd.at(pl, "origin", path + ".plane"), path + ".plane.origin");
      p.plane.x = rd.vec(rd.at(pl, "x", path + ".plane"), path + ".plane.x");
      p.plane.y = rd.vec(rd.at(pl, "y", path + ".plane"), path + ".plane.y");
      if (!(std::abs(p.plane.x.norm() - 1.0) < 1e-6 && std::abs(p.plane.y.norm() - 1.0) < 1e-6 &&
            std::abs(p.plane.x.dot(p.plane.y)) < 1e-6))
        rd.fail(pl, path + ".plane", "x and y must be orthonormal");
    }
    if (p.kind == task::TaskletKind::kForceRestricted)
      p.max_force = rd.vec(rd.at(j, "max_force", path), path + ".max_force");
    if (p.kind == task::TaskletKind::kSynchronized) {
      p.reference = rd.string(rd.at(j, "reference", path), path + ".reference");
      const io::Json& m = rd.at(j, "map", path);
      p.map.A = rd.mat(rd.at(m, "A", path + ".map"), path + ".map.A");
      p.map.t = rd.vec(rd.at(m, "t", path + ".map"), path + ".map.t");
    }
    kb.primitives.push_back(std::move(p));
  }
  for (std::size_t i = 0; i < kb.task.tasklets.size(); ++i) {
    if (primitives_of[i] != 1)
      rd.fail(prims, "primitives",
              "tasklet '" + io::excerpt(kb.task.tasklets[i].name) + "' has " + std::to_string(primitives_of[i]) +
                  " primitives (needs 1)");
  }
  return kb;
}

/// Writes a knowledge base file.
/// @param kb the knowledge base
/// @param path the file
/// @throws InvalidInput when the file cannot be written
inline void saveKnowledgeBase(const KnowledgeBase& kb, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw InvalidInput(path, "cannot open for writing");
  out << toJson(kb);
  if (!out) throw InvalidInput(path, "write failed");
}

/// Reads a knowledge base file.
/// @param path the file
/// @throws InvalidInput as `parseKnowledgeBase`, or when the file cannot be read
[[nodiscard]] inline KnowledgeBase loadKnowledgeBase(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InvalidInput(path, "cannot open file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseKnowledgeBase(ss.str(), path);
}

}  // namespace fulcrum::skill
