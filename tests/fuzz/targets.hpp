// Fuzz targets: one function per reader or decoder of outside data. Each takes arbitrary bytes and
// either gets a result, an `InvalidInput` (readers) or a refusing status (decoders). Anything else —
// a foreign exception, a broken invariant (a round trip that changes the data, an output written on
// refusal, a forgery accepted) — escapes as an exception: libFuzzer reports it as a crash, the
// corpus replay test as a failure. Shared by the libFuzzer driver (`fuzz_main.cpp`, clang,
// FULCRUM_BUILD_FUZZERS) and the plain replay test (`test_corpus.cpp`, in the README's test command).
#pragma once

#include <array>
#include <cstdint>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

#include <Eigen/Geometry>

#include "fulcrum/drivers/camera_info.hpp"
#include "fulcrum/drivers/mxt.hpp"
#include "fulcrum/fem/gmsh.hpp"
#include "fulcrum/io/demonstration.hpp"
#include "fulcrum/io/json.hpp"
#include "fulcrum/io/system_config_file.hpp"
#include "fulcrum/kinematics/system_config.hpp"
#include "fulcrum/net/teleop_link.hpp"
#include "fulcrum/skill/boundary_scorer.hpp"
#include "fulcrum/skill/instantiation.hpp"
#include "fulcrum/skill/knowledge_base.hpp"
#include "fulcrum/task/planner.hpp"
#include "fulcrum/task/task_file.hpp"

namespace fulcrum::fuzz {

/// A broken invariant: never caught by the targets.
struct Failure : std::logic_error {
  using std::logic_error::logic_error;
};

#define FULCRUM_FUZZ_REQUIRE(cond)                                                     \
  do {                                                                                 \
    if (!(cond)) throw ::fulcrum::fuzz::Failure(std::string("invariant broken: ") + #cond); \
  } while (0)

/// What a target made of its input.
struct Outcome {
  bool accepted = false;  ///< a result (readers) or kOk (decoders)
  std::string message;    ///< the refusal: InvalidInput's message or the status name
};

/// Runs a reader; `InvalidInput` is the documented refusal.
template <class F>
Outcome refusesCleanly(F&& f) {
  try {
    f();
  } catch (const InvalidInput& e) {
    return {false, e.what()};
  }
  return {true, {}};
}

inline Outcome taskFile(std::string_view in) {
  return refusesCleanly([&] {
    const task::Task t = task::parseTask(std::string(in), "fuzz.task.json");
    const task::Task back = task::parseTask(task::toJson(t), "back.task.json");
    FULCRUM_FUZZ_REQUIRE(task::toJson(back) == task::toJson(t));
    if (t.tasklets.size() <= 16) {
      (void)t.validate();
      task::PlanOptions o;
      o.max_nodes = 200000;
      o.max_seconds = 1.0;
      (void)task::plan(t, o);
    }
  });
}

inline Outcome systemConfig(std::string_view in) {
  return refusesCleanly([&] {
    const kinematics::SystemConfig c = io::parseSystemConfig(std::string(in), "fuzz.json");
    for (std::size_t i = 0; i < c.arms.size(); ++i) (void)c.makeArm(i);
    (void)io::parseSystemConfig(io::toJson(c), "back.json");
  });
}

inline Outcome knowledgeBase(std::string_view in) {
  return refusesCleanly([&] {
    const skill::KnowledgeBase kb = skill::parseKnowledgeBase(std::string(in), "fuzz.kb.json");
    const skill::KnowledgeBase back = skill::parseKnowledgeBase(skill::toJson(kb), "back.kb.json");
    FULCRUM_FUZZ_REQUIRE(skill::toJson(back) == skill::toJson(kb));
    if (kb.task.tasklets.size() <= 12) {
      skill::Environment env;
      env.objects[kb.anchor] = Eigen::Isometry3d::Identity();
      skill::InstantiationOptions o;
      o.max_samples = 200000;
      (void)skill::instantiate(kb, env, o);
    }
  });
}

inline Outcome boundaryScorer(std::string_view in) {
  return refusesCleanly([&] { (void)skill::parseBoundaryScorer(std::string(in), "fuzz.scorer.json"); });
}

inline Outcome demonstrationCsv(std::string_view in) {
  return refusesCleanly([&] {
    std::istringstream s{std::string(in)};
    const io::Demonstration d = io::readDemonstrationCsv(s, "fuzz.csv");
    std::ostringstream out;
    io::writeDemonstrationCsv(out, d);  // every name the reader accepts can be written back ...
    std::istringstream again(out.str());
    const io::Demonstration back = io::readDemonstrationCsv(again, "back.csv");
    FULCRUM_FUZZ_REQUIRE(back.arms.size() == d.arms.size());  // ... and reads back the same
    for (std::size_t a = 0; a < d.arms.size(); ++a) {
      FULCRUM_FUZZ_REQUIRE(back.arms[a].name == d.arms[a].name);
      FULCRUM_FUZZ_REQUIRE(back.arms[a].time == d.arms[a].time);
      FULCRUM_FUZZ_REQUIRE(back.arms[a].jaw == d.arms[a].jaw);
    }
  });
}

inline Outcome jigsawsKinematics(std::string_view in) {
  return refusesCleanly([&] {
    std::istringstream s{std::string(in)};
    (void)io::readJigsawsKinematics(s, "fuzz.txt");
  });
}

inline Outcome jigsawsTranscription(std::string_view in) {
  return refusesCleanly([&] {
    std::istringstream s{std::string(in)};
    const auto g = io::readJigsawsTranscription(s, "fuzz.txt");
    std::ostringstream out;
    io::writeJigsawsTranscription(out, g);
    std::istringstream again(out.str());
    const auto back = io::readJigsawsTranscription(again, "back.txt");
    FULCRUM_FUZZ_REQUIRE(back.size() == g.size());
    for (std::size_t i = 0; i < g.size(); ++i)
      FULCRUM_FUZZ_REQUIRE(back[i].start == g[i].start && back[i].end == g[i].end && back[i].label == g[i].label);
    // A task only narrows the vocabulary: knot tying refuses exactly the files with another gesture.
    bool knot_only = true;
    for (const io::JigsawsGesture& x : g)
      knot_only = knot_only && (x.label == "G1" || (x.label.size() == 3 && x.label >= "G11"));
    std::istringstream knot{std::string(in)};
    bool accepted = true;
    try {
      FULCRUM_FUZZ_REQUIRE(io::readJigsawsTranscription(knot, "fuzz.txt", "Knot_Tying").size() == g.size());
    } catch (const InvalidInput&) {
      accepted = false;
    }
    FULCRUM_FUZZ_REQUIRE(accepted == knot_only);
  });
}

inline Outcome gmsh(std::string_view in) {
  return refusesCleanly([&] {
    std::istringstream s{std::string(in)};
    const fem::GmshMesh m = fem::readGmsh(s, "fuzz.msh");
    FULCRUM_FUZZ_REQUIRE(m.mesh.elementCount() > 0);
  });
}

inline Outcome cameraInfo(std::string_view in) {
  return refusesCleanly([&] { (void)drivers::parseCameraInfo(std::string(in), "fuzz.yaml"); });
}

// Decoders: a status, outputs untouched on refusal, accepted packets re-encode to the same bytes.
inline Outcome mxtDecode(std::string_view in) {
  drivers::MxtPacket sentinel;
  sentinel.command = 0xBEEF;
  sentinel.ccount = 0xDEADBEEF;
  drivers::MxtPacket p = sentinel;
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(in.data());
  const core::Status s = drivers::decode(bytes, in.size(), p);
  std::array<std::uint8_t, drivers::kMxtPacketSize> a{}, b{};
  if (s == core::Status::kOk) {
    drivers::encode(p, a);
    FULCRUM_FUZZ_REQUIRE(in.size() == a.size() && std::memcmp(a.data(), bytes, a.size()) == 0);
  } else {
    drivers::encode(p, a);
    drivers::encode(sentinel, b);
    FULCRUM_FUZZ_REQUIRE(a == b);
  }
  return {s == core::Status::kOk, s == core::Status::kOk ? "" : std::string(core::toString(s))};
}

inline net::Key fuzzKey() {
  net::Key k{};
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(i * 13 + 5);
  return k;
}

// The slave end receiving arbitrary bytes as command packets, and the opener on its own. The first
// 8 bytes choose `now` (any double, NaN and infinities included). Random bytes never authenticate.
inline Outcome teleopReceive(std::string_view in) {
  double now = 0.0;
  if (in.size() >= 8) {
    std::memcpy(&now, in.data(), 8);
    in.remove_prefix(8);
  }
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(in.data());
  net::SlaveEndpoint slave(fuzzKey(), 3);
  net::CommandMessage m;
  m.stamp = 77;
  m.time = -12.5;
  const net::CommandMessage before = m;
  const core::Status s = slave.receive(bytes, in.size(), now, m);
  FULCRUM_FUZZ_REQUIRE(s != core::Status::kOk);  // a forgery
  FULCRUM_FUZZ_REQUIRE(m.stamp == before.stamp && m.time == before.time);
  net::PacketOpener opener(net::deriveDirectionKey(fuzzKey(), 3, net::Direction::kMasterToSlave),
                           net::Direction::kMasterToSlave);
  std::array<std::uint8_t, 256> payload;
  payload.fill(0xA5);
  std::size_t written = 99;
  std::uint8_t kind = 42;
  std::uint64_t seq = 1234;
  const core::Status o = opener.open(bytes, in.size(), payload.data(), payload.size(), written, kind, seq);
  FULCRUM_FUZZ_REQUIRE(o != core::Status::kOk);
  FULCRUM_FUZZ_REQUIRE(written == 99 && kind == 42 && seq == 1234);
  for (const std::uint8_t v : payload) FULCRUM_FUZZ_REQUIRE(v == 0xA5);
  return {false, std::string(core::toString(s)) + " / " + core::toString(o)};
}

/// A named target.
struct Target {
  const char* name;               ///< also the corpus directory under tests/fuzz/corpus/
  Outcome (*run)(std::string_view);  ///< the target
};

inline constexpr Target kTargets[] = {
    {"task_file", taskFile},
    {"system_config", systemConfig},
    {"knowledge_base", knowledgeBase},
    {"boundary_scorer", boundaryScorer},
    {"demonstration_csv", demonstrationCsv},
    {"jigsaws_kinematics", jigsawsKinematics},
    {"jigsaws_transcription", jigsawsTranscription},
    {"gmsh", gmsh},
    {"camera_info", cameraInfo},
    {"mxt_decode", mxtDecode},
    {"teleop_receive", teleopReceive},
};

/// The target of a name, or nullptr.
inline const Target* findTarget(std::string_view name) {
  for (const Target& t : kTargets)
    if (name == t.name) return &t;
  return nullptr;
}

}  // namespace fulcrum::fuzz
