/// @file
/// Recorded demonstrations ([Paper] §3.1.1): per arm, time-stamped tool-tip poses, jaw angle and an
/// optional force; fulcrum's CSV format for them (reader and writer), and readers for the JIGSAWS
/// dataset's kinematics files and gesture transcriptions. Setup-time code: malformed files throw
/// `InvalidInput` naming the file and line.
#pragma once

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <istream>
#include <ostream>
#include <string>
#include <string_view>
#include <system_error>
#include <unordered_map>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/SVD>

#include "fulcrum/core/invalid_input.hpp"

namespace fulcrum::io {

/// One arm's recording: equally long columns, one entry per sample, time strictly increasing.
struct ArmTrack {
  std::string name;                             ///< e.g. "left", "right", "camera"
  std::vector<double> time;                     ///< [s]
  std::vector<Eigen::Vector3d> position;        ///< tool tip [m]
  std::vector<Eigen::Quaterniond> orientation;  ///< tool frame (unit quaternions)
  std::vector<double> jaw;             ///< jaw angle [rad] (or a gripper opening; larger = more open)
  std::vector<Eigen::Vector3d> force;  ///< tip force [N]; empty when the recording has none

  /// Number of samples.
  [[nodiscard]] std::size_t size() const noexcept { return time.size(); }
  /// True when the track carries forces.
  [[nodiscard]] bool hasForce() const noexcept { return !force.empty(); }
};

/// A demonstration: one track per arm.
struct Demonstration {
  std::vector<ArmTrack> arms;  ///< in the order they first appear in the file

  /// The track named `name`, or nullptr.
  /// @param name the arm's name
  [[nodiscard]] const ArmTrack* arm(std::string_view name) const noexcept {
    for (const ArmTrack& a : arms) {
      if (a.name == name) return &a;
    }
    return nullptr;
  }
};

namespace detail {

// Splits `line` at `sep` (',' or whitespace when sep == ' ') into views; returns the count.
inline std::size_t splitFields(std::string_view line, char sep, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t i = 0;
  if (sep == ' ') {
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
      const std::size_t b = i;
      while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
      if (i > b) out.push_back(line.substr(b, i - b));
    }
  } else {
    for (;;) {
      const std::size_t e = line.find(sep, i);
      std::string_view f = line.substr(i, e == std::string_view::npos ? std::string_view::npos : e - i);
      while (!f.empty() && (f.front() == ' ' || f.front() == '\t')) f.remove_prefix(1);
      while (!f.empty() && (f.back() == ' ' || f.back() == '\t')) f.remove_suffix(1);
      out.push_back(f);
      if (e == std::string_view::npos) break;
      i = e + 1;
    }
  }
  return out.size();
}

// A finite double from the whole field, or false.
inline bool parseDouble(std::string_view f, double& v) {
  if (!f.empty() && f.front() == '+') f.remove_prefix(1);
  const auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), v);
  return ec == std::errc() && end == f.data() + f.size() && std::isfinite(v);
}

inline bool parseLong(std::string_view f, long& v) {
  const auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), v);
  return ec == std::errc() && end == f.data() + f.size();
}

inline std::string where(const std::string& name, long line) {
  return name + ":" + std::to_string(line);
}

// Reads the next line (without '\r'); false at end of file.
inline bool nextLine(std::istream& in, std::string& line, long& number) {
  if (!std::getline(in, line)) return false;
  ++number;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return true;
}

}  // namespace detail

/// The first line of fulcrum's demonstration CSV.
inline constexpr std::string_view kDemonstrationCsvMagic = "# fulcrum demonstration v1";

/// Reads fulcrum's demonstration CSV. Format (UTF-8 text, `\n` or `\r\n`):
///
///     # fulcrum demonstration v1
///     arm,t,x,y,z,qw,qx,qy,qz,jaw[,fx,fy,fz]
///     left,0.000,0.0123,-0.0040,0.0871,1,0,0,0,0.61
///     …
///
/// one row per sample of one arm (arms may interleave); SI units (s, m, rad, N); the quaternion is
/// normalised on reading (a norm off by more than 1 % is an error); per arm, time strictly
/// increases. With the force columns in the header every row must carry them. Blank lines and lines
/// starting with `#` after the header are ignored.
/// @param in the stream
/// @param name used in error messages (the file name)
/// @throws InvalidInput "name:line: …" for a missing magic line or header, a wrong field count, a
///         field that is not a finite number, an empty arm name, a bad quaternion, or time that does
///         not increase
[[nodiscard]] inline Demonstration readDemonstrationCsv(std::istream& in,
                                                        const std::string& name = "demonstration.csv") {
  std::string line;
  long number = 0;
  if (!detail::nextLine(in, line, number) || line != kDemonstrationCsvMagic) {
    throw InvalidInput(detail::where(name, number == 0 ? 1 : number),
                       "expected the first line '" + std::string(kDemonstrationCsvMagic) + "'");
  }
  if (!detail::nextLine(in, line, number))
    throw InvalidInput(detail::where(name, number + 1), "missing the column header");
  std::vector<std::string_view> f;
  const std::size_t columns = detail::splitFields(line, ',', f);
  static constexpr std::string_view kColumns[] = {"arm", "t",  "x",   "y",  "z",  "qw", "qx",
                                                  "qy",  "qz", "jaw", "fx", "fy", "fz"};
  if (columns != 10 && columns != 13)
    throw InvalidInput(detail::where(name, number),
                       "the header must name 10 or 13 columns (arm,t,x,y,z,qw,qx,qy,qz,jaw[,fx,fy,fz])");
  for (std::size_t c = 0; c < columns; ++c) {
    if (f[c] != kColumns[c])
      throw InvalidInput(detail::where(name, number),
                         "column " + std::to_string(c + 1) + " must be '" + std::string(kColumns[c]) + "'");
  }
  const bool with_force = columns == 13;
  Demonstration demo;
  std::unordered_map<std::string, std::size_t> arm_index;
  double v[12];
  while (detail::nextLine(in, line, number)) {
    if (line.find_first_not_of(" \t") == std::string::npos || line.front() == '#') continue;
    if (detail::splitFields(line, ',', f) != columns) {
      throw InvalidInput(detail::where(name, number), "expected " + std::to_string(columns) +
                                                          " fields, found " + std::to_string(f.size()));
    }
    if (f[0].empty()) throw InvalidInput(detail::where(name, number), "empty arm name");
    if (f[0].front() == '#')
      throw InvalidInput(detail::where(name, number), "an arm name must not start with '#' (a comment)");
    for (std::size_t c = 1; c < columns; ++c) {
      if (!detail::parseDouble(f[c], v[c - 1])) {
        throw InvalidInput(
            detail::where(name, number),
            "field '" + std::string(kColumns[c]) + "' is not a finite number: '" + core::excerpt(f[c]) + "'");
      }
    }
    // Arms by name in a hash map: linear time in the rows, however many arms.
    const auto found = arm_index.try_emplace(std::string(f[0]), demo.arms.size());
    if (found.second) {
      demo.arms.push_back({});
      demo.arms.back().name = found.first->first;
    }
    ArmTrack* arm = &demo.arms[found.first->second];
    if (!arm->time.empty() && !(v[0] > arm->time.back())) {
      throw InvalidInput(detail::where(name, number), "time of arm '" + core::excerpt(arm->name) + "' does not increase");
    }
    Eigen::Quaterniond q(v[4], v[5], v[6], v[7]);
    if (std::abs(q.norm() - 1.0) > 0.01)
      throw InvalidInput(detail::where(name, number),
                         "the quaternion is not unit (norm " + std::to_string(q.norm()) + ")");
    q.normalize();
    arm->time.push_back(v[0]);
    arm->position.emplace_back(v[1], v[2], v[3]);
    arm->orientation.push_back(q);
    arm->jaw.push_back(v[8]);
    if (with_force) arm->force.emplace_back(v[9], v[10], v[11]);
  }
  if (demo.arms.empty()) throw InvalidInput(detail::where(name, number), "no samples");
  return demo;
}

/// Writes `demo` in fulcrum's demonstration CSV (arms one after the other; shortest round-trip
/// decimals from `std::to_chars`, so reading it back gives the same numbers bit for bit). Forces are written
/// when every arm has them.
/// @param out the stream
/// @param demo the demonstration (columns of equal length per arm)
/// @throws InvalidInput for an arm whose columns differ in length, or whose name would not read
///         back (empty; starting with '#'; containing ',', a line break, or a leading or trailing
///         space or tab); nothing is written then
inline void writeDemonstrationCsv(std::ostream& out, const Demonstration& demo) {
  bool with_force = !demo.arms.empty();
  for (const ArmTrack& a : demo.arms) {
    const std::string& nm = a.name;
    if (nm.empty() || nm.front() == '#' || nm.find_first_of(",\n\r") != std::string::npos ||
        nm.front() == ' ' || nm.front() == '\t' || nm.back() == ' ' || nm.back() == '\t')
      throw InvalidInput("arm '" + core::excerpt(nm) + "'",
                         "this name would not read back (empty, leading '#', ',', line break, or outer blanks)");
    const std::size_t n = a.time.size();
    if (a.position.size() != n || a.orientation.size() != n || a.jaw.size() != n ||
        (a.hasForce() && a.force.size() != n)) {
      throw InvalidInput("arm '" + a.name + "'", "columns of different lengths");
    }
    with_force = with_force && a.hasForce();
  }
  out << kDemonstrationCsvMagic << "\narm,t,x,y,z,qw,qx,qy,qz,jaw" << (with_force ? ",fx,fy,fz" : "") << "\n";
  char buf[64];
  const auto put = [&](double x) {
    const auto r = std::to_chars(buf, buf + sizeof buf, x);
    out << ',' << std::string_view(buf, static_cast<std::size_t>(r.ptr - buf));
  };
  for (const ArmTrack& a : demo.arms) {
    for (std::size_t i = 0; i < a.size(); ++i) {
      out << a.name;
      put(a.time[i]);
      for (int k = 0; k < 3; ++k) put(a.position[i](k));
      const Eigen::Quaterniond& q = a.orientation[i];
      put(q.w());
      put(q.x());
      put(q.y());
      put(q.z());
      put(a.jaw[i]);
      if (with_force) {
        for (int k = 0; k < 3; ++k) put(a.force[i](k));
      }
      out << '\n';
    }
  }
}

/// One of the four 19-column blocks of a JIGSAWS kinematics row, for every frame.
struct JigsawsManipulator {
  std::vector<Eigen::Vector3d> position;          ///< tool tip [m]
  std::vector<Eigen::Matrix3d> rotation;          ///< tool frame, read row by row
  std::vector<Eigen::Vector3d> linear_velocity;   ///< [m/s]
  std::vector<Eigen::Vector3d> angular_velocity;  ///< [rad/s]
  std::vector<double> gripper;                    ///< gripper angle [rad]
};

/// A JIGSAWS kinematics file: 76 whitespace-separated columns per frame = master left, master right,
/// slave left, slave right (19 each: position 3, rotation 9 row by row, linear velocity 3, angular
/// velocity 3, gripper angle 1), one row per frame at 30 Hz.
struct JigsawsKinematics {
  JigsawsManipulator master_left;   ///< columns 1–19
  JigsawsManipulator master_right;  ///< columns 20–38
  JigsawsManipulator slave_left;    ///< columns 39–57
  JigsawsManipulator slave_right;   ///< columns 58–76
  double rate = 30.0;               ///< frames per second

  /// Number of frames.
  [[nodiscard]] std::size_t frames() const noexcept { return slave_left.position.size(); }

  /// The slave arms as a `Demonstration` ("left", "right"; time = frame index / rate; the rotation
  /// made orthonormal by its nearest rotation, polar decomposition via SVD; jaw = gripper angle).
  [[nodiscard]] Demonstration slaves() const { return toDemonstration(slave_left, slave_right); }
  /// The master arms likewise.
  [[nodiscard]] Demonstration masters() const { return toDemonstration(master_left, master_right); }

 private:
  Demonstration toDemonstration(const JigsawsManipulator& left, const JigsawsManipulator& right) const;
};

/// Reads a JIGSAWS kinematics file (`<task>_<subject><trial>.txt` under `kinematics/AllGestures/`).
/// Parsing uses `std::from_chars`; a 1735-frame file takes a few milliseconds.
/// @param in the stream
/// @param name used in error messages
/// @param rate frames per second (30 for JIGSAWS)
/// @throws InvalidInput "name:line: …" for a row without 76 fields, a field that is not a finite
///         number, or an empty file
[[nodiscard]] inline JigsawsKinematics readJigsawsKinematics(std::istream& in,
                                                             const std::string& name = "kinematics.txt",
                                                             double rate = 30.0) {
  if (!(rate > 0.0) || !std::isfinite(rate)) throw InvalidInput("rate", "must be positive and finite");
  JigsawsKinematics k;
  k.rate = rate;
  JigsawsManipulator* blocks[4] = {&k.master_left, &k.master_right, &k.slave_left, &k.slave_right};
  std::string line;
  long number = 0;
  std::vector<std::string_view> f;
  f.reserve(80);
  double v[19];
  while (detail::nextLine(in, line, number)) {
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    if (detail::splitFields(line, ' ', f) != 76)
      throw InvalidInput(detail::where(name, number),
                         "expected 76 fields, found " + std::to_string(f.size()));
    for (int b = 0; b < 4; ++b) {
      for (int c = 0; c < 19; ++c) {
        if (!detail::parseDouble(f[static_cast<std::size_t>(19 * b + c)], v[c])) {
          throw InvalidInput(detail::where(name, number),
                             "column " + std::to_string(19 * b + c + 1) + " is not a finite number: '" +
                                 core::excerpt(f[static_cast<std::size_t>(19 * b + c)]) + "'");
        }
      }
      JigsawsManipulator& m = *blocks[b];
      m.position.emplace_back(v[0], v[1], v[2]);
      Eigen::Matrix3d r;
      r << v[3], v[4], v[5], v[6], v[7], v[8], v[9], v[10], v[11];
      m.rotation.push_back(r);
      m.linear_velocity.emplace_back(v[12], v[13], v[14]);
      m.angular_velocity.emplace_back(v[15], v[16], v[17]);
      m.gripper.push_back(v[18]);
    }
  }
  if (k.frames() == 0) throw InvalidInput(detail::where(name, number), "no frames");
  return k;
}

/// JIGSAWS' gesture vocabulary: G1 … G15.
inline constexpr long kJigsawsGestureCount = 15;
/// The largest frame number a transcription may name (a year at 30 Hz).
inline constexpr long kJigsawsMaxFrame = 1'000'000'000;

/// One labelled gesture of a JIGSAWS transcription: frames `start` … `end` (1-based, inclusive).
struct JigsawsGesture {
  long start = 0;     ///< first frame (1-based)
  long end = 0;       ///< last frame (inclusive)
  std::string label;  ///< "G1" … "G15"
};

/// The gestures a JIGSAWS task's transcriptions may use, as a bit set (bit k for G<k>).
/// Knot tying uses G1, G11, G12, G13, G14 and G15 (the data set's own description, and every
/// transcription of the development split). For any other task name — suturing and needle passing
/// included, whose transcriptions this project has not seen — the whole vocabulary G1 … G15: a
/// reader does not refuse what it cannot check.
/// @param task the task's name as in the trial names ("Knot_Tying"); empty: any task
[[nodiscard]] inline std::uint32_t jigsawsGestureSet(std::string_view task) noexcept {
  if (task == "Knot_Tying") return (1U << 1) | (1U << 11) | (1U << 12) | (1U << 13) | (1U << 14) | (1U << 15);
  return ((1U << (kJigsawsGestureCount + 1)) - 1U) & ~1U;
}

/// The task of a JIGSAWS trial name: what precedes the last '_' ("Knot_Tying" of
/// "Knot_Tying_B001"); empty when the name has no '_'.
/// @param trial the trial's name (a file name without its folder and extension)
[[nodiscard]] inline std::string jigsawsTaskOf(std::string_view trial) {
  const std::size_t us = trial.rfind('_');
  return us == std::string_view::npos ? std::string() : std::string(trial.substr(0, us));
}

/// The subject of a JIGSAWS trial name: the letters between the last '_' and the trial number
/// ("Knot_Tying_B001" → "B"); empty when the name is not `<task>_<subject><digits>` (no digits at
/// the end, or no letters before them).
[[nodiscard]] inline std::string jigsawsSubjectOf(std::string_view trial) {
  const std::size_t us = trial.rfind('_');
  const std::size_t b = us == std::string_view::npos ? 0 : us + 1;
  std::size_t d = trial.size();
  while (d > b && trial[d - 1] >= '0' && trial[d - 1] <= '9') --d;
  if (d == trial.size() || d <= b) return {};
  return std::string(trial.substr(b, d - b));
}

/// Reads a JIGSAWS transcription (`transcriptions/<task>_<subject><trial>.txt`): lines
/// `start end G<k>`, gestures in increasing, non-overlapping order.
/// @param in the stream
/// @param name used in error messages
/// @param task the trial's task ("Knot_Tying"; `jigsawsTaskOf`): its labels must be in
///        `jigsawsGestureSet(task)`; empty: any of G1 … G15
/// @throws InvalidInput "name:line: …" for a line that is not `start end G<k>` (k in 1..15, no
///         leading zero), a gesture the task does not use, start > end, a start below 1, an end
///         past `kJigsawsMaxFrame`, a gesture that overlaps or precedes the previous one, or an
///         empty file
[[nodiscard]] inline std::vector<JigsawsGesture> readJigsawsTranscription(
    std::istream& in, const std::string& name = "transcription.txt", std::string_view task = {}) {
  const std::uint32_t allowed = jigsawsGestureSet(task);
  std::vector<JigsawsGesture> out;
  std::string line;
  long number = 0;
  std::vector<std::string_view> f;
  while (detail::nextLine(in, line, number)) {
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    JigsawsGesture g;
    long k = 0;
    // Labels as JIGSAWS writes them: G1 … G15, no leading zero.
    if (detail::splitFields(line, ' ', f) != 3 || !detail::parseLong(f[0], g.start) ||
        !detail::parseLong(f[1], g.end) || f[2].size() < 2 || f[2][0] != 'G' || f[2][1] == '0' ||
        !detail::parseLong(f[2].substr(1), k) || k < 1 || k > kJigsawsGestureCount) {
      throw InvalidInput(detail::where(name, number),
                         "expected 'start end G<k>' with k in 1..15, found '" + core::excerpt(line) + "'");
    }
    g.label = std::string(f[2]);
    if ((allowed & (1U << k)) == 0) {
      std::string vocabulary;
      for (long m = 1; m <= kJigsawsGestureCount; ++m)
        if ((allowed & (1U << m)) != 0) vocabulary += (vocabulary.empty() ? "G" : ", G") + std::to_string(m);
      throw InvalidInput(detail::where(name, number),
                         g.label + " is not a gesture of " + std::string(task) + " (" + vocabulary + ")");
    }
    if (g.start < 1 || g.start > g.end || g.end > kJigsawsMaxFrame)
      throw InvalidInput(detail::where(name, number),
                         "needs 1 <= start <= end <= " + std::to_string(kJigsawsMaxFrame));
    if (!out.empty() && g.start <= out.back().end)
      throw InvalidInput(detail::where(name, number), "overlaps or precedes the previous gesture");
    out.push_back(std::move(g));
  }
  if (out.empty()) throw InvalidInput(detail::where(name, number), "no gestures");
  return out;
}

/// The files of one JIGSAWS trial.
struct JigsawsTrialFiles {
  std::string name;           ///< e.g. "Knot_Tying_B001"
  std::string subject;        ///< e.g. "B": the letters between the last '_' and the trial number
  std::string task;           ///< e.g. "Knot_Tying": what precedes the last '_' (`jigsawsTaskOf`)
  std::string kinematics;     ///< `kinematics/AllGestures/<name>.txt`
  std::string transcription;  ///< `transcriptions/<name>.txt`
};

/// The trials of a JIGSAWS task folder (e.g. `.../Knot_Tying`) that have both a kinematics file
/// and a transcription, in name order.
/// @param dir the task folder, holding `kinematics/AllGestures/` and `transcriptions/`
/// @throws InvalidInput when either sub-folder is missing, or a trial name has no subject letters
///         followed by a trial number (`<task>_<subject><digits>`)
[[nodiscard]] inline std::vector<JigsawsTrialFiles> findJigsawsTrials(const std::string& dir) {
  namespace fs = std::filesystem;
  const fs::path kin = fs::path(dir) / "kinematics" / "AllGestures", tr = fs::path(dir) / "transcriptions";
  std::error_code ec;
  if (!fs::is_directory(kin, ec) || !fs::is_directory(tr, ec))
    throw InvalidInput(dir,
                       "is not a JIGSAWS task folder (needs kinematics/AllGestures/ and transcriptions/)");
  std::vector<JigsawsTrialFiles> out;
  for (const fs::directory_entry& e : fs::directory_iterator(tr, ec)) {
    std::error_code fe;
    if (!e.is_regular_file(fe) || e.path().extension() != ".txt") continue;
    const std::string name = e.path().stem().string();
    const fs::path k = kin / (name + ".txt");
    if (!fs::is_regular_file(k, ec)) continue;
    std::string subject = jigsawsSubjectOf(name);
    if (subject.empty())
      throw InvalidInput((tr / (name + ".txt")).string(), "trial name is not <task>_<subject><number>");
    out.push_back({name, std::move(subject), jigsawsTaskOf(name), k.string(), e.path().string()});
  }
  if (ec) throw InvalidInput(dir, "cannot be listed: " + ec.message());
  std::sort(out.begin(), out.end(),
            [](const JigsawsTrialFiles& a, const JigsawsTrialFiles& b) { return a.name < b.name; });
  return out;
}

inline Demonstration JigsawsKinematics::toDemonstration(const JigsawsManipulator& left,
                                                        const JigsawsManipulator& right) const {
  Demonstration d;
  const JigsawsManipulator* src[2] = {&left, &right};
  const char* names[2] = {"left", "right"};
  for (int a = 0; a < 2; ++a) {
    ArmTrack t;
    t.name = names[a];
    const JigsawsManipulator& m = *src[a];
    const std::size_t n = m.position.size();
    t.time.resize(n);
    t.orientation.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      t.time[i] = static_cast<double>(i) / rate;
      // The recorded matrices are only approximately orthonormal: take the nearest rotation.
      const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m.rotation[i], Eigen::ComputeFullU | Eigen::ComputeFullV);
      Eigen::Matrix3d r = svd.matrixU() * svd.matrixV().transpose();
      if (r.determinant() < 0.0) {
        Eigen::Matrix3d u = svd.matrixU();
        u.col(2) *= -1.0;
        r = u * svd.matrixV().transpose();
      }
      t.orientation[i] = Eigen::Quaterniond(r).normalized();
    }
    t.position = m.position;
    t.jaw = m.gripper;
    d.arms.push_back(std::move(t));
  }
  return d;
}

/// Writes a demonstration's two arms as a JIGSAWS kinematics file (76 columns): the slave blocks
/// carry the arms ("left", "right"), the master blocks the same motion (JIGSAWS' masters move at a
/// scale; fulcrum's readers use the slaves); velocities by central differences; gripper = jaw.
/// Numbers are written with 17 significant digits, so `readJigsawsKinematics` restores them exactly.
/// @param out the stream
/// @param demo a demonstration with arms "left" and "right" of equal length
/// @throws InvalidInput when an arm is missing or the lengths differ
inline void writeJigsawsKinematics(std::ostream& out, const Demonstration& demo) {
  const ArmTrack* arms[2] = {demo.arm("left"), demo.arm("right")};
  if (arms[0] == nullptr || arms[1] == nullptr)
    throw InvalidInput("JIGSAWS writer", "needs arms 'left' and 'right'");
  const std::size_t n = arms[0]->size();
  if (arms[1]->size() != n || n < 2)
    throw InvalidInput("JIGSAWS writer", "the arms need equal lengths (≥ 2 samples)");
  char buf[32];
  const auto put = [&](double v) {
    std::snprintf(buf, sizeof buf, "%.17g", v);
    out << buf << ' ';
  };
  for (std::size_t i = 0; i < n; ++i) {
    for (int block = 0; block < 4; ++block) {
      const ArmTrack& a = *arms[block % 2];
      const std::size_t lo = i == 0 ? 0 : i - 1, hi = i + 1 == n ? i : i + 1;
      const double dt = a.time[hi] - a.time[lo];
      const Eigen::Vector3d v = (a.position[hi] - a.position[lo]) / dt;
      const Eigen::AngleAxisd w(a.orientation[lo].conjugate() * a.orientation[hi]);
      const Eigen::Vector3d omega = a.orientation[lo] * (w.axis() * (w.angle() / dt));
      const Eigen::Matrix3d r = a.orientation[i].toRotationMatrix();
      for (int k = 0; k < 3; ++k) put(a.position[i](k));
      for (int rr = 0; rr < 3; ++rr)
        for (int c = 0; c < 3; ++c) put(r(rr, c));
      for (int k = 0; k < 3; ++k) put(v(k));
      for (int k = 0; k < 3; ++k) put(omega(k));
      put(a.jaw[i]);
    }
    out << '\n';
  }
}

/// Writes a JIGSAWS transcription (`start end G<k>` per line).
/// @param out the stream
/// @param gestures in order
inline void writeJigsawsTranscription(std::ostream& out, const std::vector<JigsawsGesture>& gestures) {
  for (const JigsawsGesture& g : gestures) out << g.start << ' ' << g.end << ' ' << g.label << " \n";
}

}  // namespace fulcrum::io
