/// @file
/// The Mitsubishi MELFA real-time external control packet ("MXT" mode, [Paper] §2: the RV-6SL arms
/// are driven over Ethernet at the controller's cycle): one 196-byte little-endian UDP datagram,
/// the same layout in both directions. An explicit byte-by-byte codec (no struct overlay, so host
/// byte order and padding never matter), field validation with a reason for every refusal, and the
/// mapping between the OPW inverse-kinematics branch and the controller's structural flags.
///
/// Layout (offsets in bytes): 0 Command u16 (0 none, 1 move, 255 end); 2 SendType u16 (0 none,
/// 1 pose, 2 joint, 3 pulse, 4–11 monitor types); 4 RecvType u16 (same codes); 6 reserve u16;
/// 8 data (40 B: pose x, y, z [mm], a, b, c [rad], l1, l2 float32 + FLG1, FLG2 u32; joint j1…j8
/// float32 [rad]; pulse 8 × int32); 48 SendIOType u16, 50 RecvIOType u16 (0 none, 1 input,
/// 2 output); 52 BitTop, 54 BitMask, 56 IoData u16; 58 TCount u16 (controller cycles without
/// communication); 60 CCount u32 (packet counter); three monitor slots at 64, 108, 152, each
/// RecvType u16, reserve u16, 40 B data.
///
/// MXT has no checksum: corruption is caught only where it breaks a field (an unknown code, a
/// non-finite float in a pose or joint block, a wrong length). Decoding is loop code: `noexcept`,
/// no allocation, a status and a reason.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <numbers>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "fulcrum/core/finite.hpp"
#include "fulcrum/core/rotation.hpp"
#include "fulcrum/core/status.hpp"
#include "fulcrum/core/wire.hpp"
#include "fulcrum/kinematics/opw.hpp"

namespace fulcrum::drivers {

using core::Status;

/// The packet's size on the wire [bytes].
inline constexpr std::size_t kMxtPacketSize = 196;

/// Command codes (offset 0).
enum class MxtCommand : std::uint16_t {
  kNone = 0,   ///< no motion (keep-alive / read back)
  kMove = 1,   ///< move to the data block's target this cycle
  kEnd = 255,  ///< leave real-time control
};

/// Data types of SendType / RecvType (offsets 2, 4) and of the monitor slots.
enum class MxtDataType : std::uint16_t {
  kNone = 0,   ///< no data
  kPose = 1,   ///< XYZ pose [mm], ABC [rad], structural flags
  kJoint = 2,  ///< joint angles [rad]
  kPulse = 3,  ///< motor encoder pulses
  // 4–11: monitor types (command / feedback values, currents); carried, not interpreted.
};

/// The largest data type code the controller defines (monitor types end at 11).
inline constexpr std::uint16_t kMxtMaxDataType = 11;

/// A pose block: position of the flange (or the controller's TOOL point) in the robot base frame
/// [mm], orientation as fixed-axis angles R = Rz(c)·Ry(b)·Rx(a) [rad], two additional axes, and the
/// structural flags.
struct MxtPose {
  std::array<float, 3> xyz{};  ///< [mm]
  std::array<float, 3> abc{};  ///< [rad]
  float l1 = 0;                ///< additional axis 1
  float l2 = 0;                ///< additional axis 2
  std::uint32_t flg1 =
      0;  ///< FLG1: bit 2 right (1) / left, bit 1 above (1) / below, bit 0 non-flip (1) / flip
  std::uint32_t flg2 = 0;  ///< FLG2: multi-turn data, a signed 4-bit turn count per joint, J1 in bits 0–3
};

/// The raw 40-byte data block (little-endian on the wire).
using MxtData = std::array<std::uint8_t, 40>;

/// A monitor slot (offsets 64, 108, 152).
struct MxtMonitor {
  std::uint16_t recv_type = 0;  ///< `MxtDataType` code of `data`
  std::uint16_t reserve = 0;    ///< reserved
  MxtData data{};               ///< the block
};

/// One MXT packet, every field of the wire layout.
struct MxtPacket {
  std::uint16_t command = 0;            ///< `MxtCommand` code
  std::uint16_t send_type = 0;          ///< `MxtDataType` of `data`
  std::uint16_t recv_type = 0;          ///< `MxtDataType` requested back
  std::uint16_t reserve = 0;            ///< reserved
  MxtData data{};                       ///< the data block
  std::uint16_t send_io_type = 0;       ///< 0 none, 1 input, 2 output
  std::uint16_t recv_io_type = 0;       ///< 0 none, 1 input, 2 output
  std::uint16_t bit_top = 0;            ///< first I/O bit
  std::uint16_t bit_mask = 0;           ///< I/O mask
  std::uint16_t io_data = 0;            ///< I/O data
  std::uint16_t tcount = 0;             ///< controller cycles without communication
  std::uint32_t ccount = 0;             ///< packet counter
  std::array<MxtMonitor, 3> monitor{};  ///< monitor slots
};

/// Why a datagram was refused.
enum class MxtReject : std::uint8_t {
  kNone,            ///< accepted
  kWrongLength,     ///< not 196 bytes (short or long)
  kUnknownCommand,  ///< Command not 0, 1 or 255
  kUnknownType,     ///< SendType, RecvType or a monitor type above 11
  kUnknownIoType,   ///< SendIOType or RecvIOType above 2
  kNonFinite,       ///< a pose or joint block holds NaN or infinity
};

/// A short text for a refusal reason.
/// @param r the reason
/// @return a static string
[[nodiscard]] constexpr const char* describe(MxtReject r) noexcept {
  switch (r) {
    case MxtReject::kNone:
      return "accepted";
    case MxtReject::kWrongLength:
      return "not 196 bytes";
    case MxtReject::kUnknownCommand:
      return "unknown Command (not 0, 1, 255)";
    case MxtReject::kUnknownType:
      return "unknown data type (above 11)";
    case MxtReject::kUnknownIoType:
      return "unknown I/O type (above 2)";
    case MxtReject::kNonFinite:
      return "non-finite value in a pose or joint block";
  }
  return "?";
}

namespace detail {

using core::wire::getF32;
using core::wire::getU16;
using core::wire::getU32;
using core::wire::putF32;
using core::wire::putU16;
using core::wire::putU32;

inline bool finiteBlock(std::uint16_t type, const MxtData& d) noexcept {
  // Pose and joint blocks both open with eight float32 (the pose's flags follow as integers).
  if (type != static_cast<std::uint16_t>(MxtDataType::kPose) &&
      type != static_cast<std::uint16_t>(MxtDataType::kJoint))
    return true;
  for (int i = 0; i < 8; ++i) {
    if (!std::isfinite(getF32(d.data() + 4 * i))) return false;
  }
  return true;
}

}  // namespace detail

/// Writes a pose into a data block.
/// @param pose the pose
/// @param[out] d the block
inline void packPose(const MxtPose& pose, MxtData& d) noexcept {
  for (int i = 0; i < 3; ++i) detail::putF32(d.data() + 4 * i, pose.xyz[static_cast<std::size_t>(i)]);
  for (int i = 0; i < 3; ++i) detail::putF32(d.data() + 12 + 4 * i, pose.abc[static_cast<std::size_t>(i)]);
  detail::putF32(d.data() + 24, pose.l1);
  detail::putF32(d.data() + 28, pose.l2);
  detail::putU32(d.data() + 32, pose.flg1);
  detail::putU32(d.data() + 36, pose.flg2);
}
/// Reads a pose from a data block.
/// @param d the block
/// @return the pose
[[nodiscard]] inline MxtPose unpackPose(const MxtData& d) noexcept {
  MxtPose p;
  for (int i = 0; i < 3; ++i) p.xyz[static_cast<std::size_t>(i)] = detail::getF32(d.data() + 4 * i);
  for (int i = 0; i < 3; ++i) p.abc[static_cast<std::size_t>(i)] = detail::getF32(d.data() + 12 + 4 * i);
  p.l1 = detail::getF32(d.data() + 24);
  p.l2 = detail::getF32(d.data() + 28);
  p.flg1 = detail::getU32(d.data() + 32);
  p.flg2 = detail::getU32(d.data() + 36);
  return p;
}
/// Writes joint angles j1…j8 [rad] into a data block (the last 8 bytes zero).
/// @param j the angles
/// @param[out] d the block
inline void packJoints(const std::array<float, 8>& j, MxtData& d) noexcept {
  d.fill(0);
  for (int i = 0; i < 8; ++i) detail::putF32(d.data() + 4 * i, j[static_cast<std::size_t>(i)]);
}
/// Reads joint angles j1…j8 [rad] from a data block.
/// @param d the block
/// @return the angles
[[nodiscard]] inline std::array<float, 8> unpackJoints(const MxtData& d) noexcept {
  std::array<float, 8> j{};
  for (int i = 0; i < 8; ++i) j[static_cast<std::size_t>(i)] = detail::getF32(d.data() + 4 * i);
  return j;
}
/// Writes encoder pulses into a data block (the last 8 bytes zero).
/// @param p pulses per joint
/// @param[out] d the block
inline void packPulses(const std::array<std::int32_t, 8>& p, MxtData& d) noexcept {
  d.fill(0);
  for (int i = 0; i < 8; ++i)
    detail::putU32(d.data() + 4 * i, static_cast<std::uint32_t>(p[static_cast<std::size_t>(i)]));
}
/// Reads encoder pulses from a data block.
/// @param d the block
/// @return pulses per joint
[[nodiscard]] inline std::array<std::int32_t, 8> unpackPulses(const MxtData& d) noexcept {
  std::array<std::int32_t, 8> p{};
  for (int i = 0; i < 8; ++i)
    p[static_cast<std::size_t>(i)] = static_cast<std::int32_t>(detail::getU32(d.data() + 4 * i));
  return p;
}

/// Encodes a packet into its 196 wire bytes (every field, little-endian).
/// @param p the packet
/// @param[out] out the bytes
inline void encode(const MxtPacket& p, std::array<std::uint8_t, kMxtPacketSize>& out) noexcept {
  std::uint8_t* b = out.data();
  detail::putU16(b + 0, p.command);
  detail::putU16(b + 2, p.send_type);
  detail::putU16(b + 4, p.recv_type);
  detail::putU16(b + 6, p.reserve);
  std::memcpy(b + 8, p.data.data(), p.data.size());
  detail::putU16(b + 48, p.send_io_type);
  detail::putU16(b + 50, p.recv_io_type);
  detail::putU16(b + 52, p.bit_top);
  detail::putU16(b + 54, p.bit_mask);
  detail::putU16(b + 56, p.io_data);
  detail::putU16(b + 58, p.tcount);
  detail::putU32(b + 60, p.ccount);
  for (std::size_t m = 0; m < 3; ++m) {
    std::uint8_t* s = b + 64 + 44 * m;
    detail::putU16(s, p.monitor[m].recv_type);
    detail::putU16(s + 2, p.monitor[m].reserve);
    std::memcpy(s + 4, p.monitor[m].data.data(), p.monitor[m].data.size());
  }
}

/// Decodes and validates a datagram.
/// @param bytes the datagram
/// @param size its length [bytes]
/// @param[out] out the packet; untouched unless `kOk`
/// @param[out] why the refusal reason (optional; `kNone` when accepted)
/// @return `kOk`, or `kMalformed` with `why` set
[[nodiscard]] inline Status decode(const std::uint8_t* bytes, std::size_t size, MxtPacket& out,
                                   MxtReject* why = nullptr) noexcept {
  const auto refuse = [&](MxtReject r) {
    if (why != nullptr) *why = r;
    return Status::kMalformed;
  };
  if (bytes == nullptr || size != kMxtPacketSize) return refuse(MxtReject::kWrongLength);
  MxtPacket p;
  p.command = detail::getU16(bytes + 0);
  p.send_type = detail::getU16(bytes + 2);
  p.recv_type = detail::getU16(bytes + 4);
  p.reserve = detail::getU16(bytes + 6);
  std::memcpy(p.data.data(), bytes + 8, p.data.size());
  p.send_io_type = detail::getU16(bytes + 48);
  p.recv_io_type = detail::getU16(bytes + 50);
  p.bit_top = detail::getU16(bytes + 52);
  p.bit_mask = detail::getU16(bytes + 54);
  p.io_data = detail::getU16(bytes + 56);
  p.tcount = detail::getU16(bytes + 58);
  p.ccount = detail::getU32(bytes + 60);
  for (std::size_t m = 0; m < 3; ++m) {
    const std::uint8_t* s = bytes + 64 + 44 * m;
    p.monitor[m].recv_type = detail::getU16(s);
    p.monitor[m].reserve = detail::getU16(s + 2);
    std::memcpy(p.monitor[m].data.data(), s + 4, p.monitor[m].data.size());
  }
  if (p.command != 0 && p.command != 1 && p.command != 255) return refuse(MxtReject::kUnknownCommand);
  if (p.send_type > kMxtMaxDataType || p.recv_type > kMxtMaxDataType) return refuse(MxtReject::kUnknownType);
  for (const MxtMonitor& m : p.monitor) {
    if (m.recv_type > kMxtMaxDataType) return refuse(MxtReject::kUnknownType);
  }
  if (p.send_io_type > 2 || p.recv_io_type > 2) return refuse(MxtReject::kUnknownIoType);
  if (!detail::finiteBlock(p.send_type, p.data)) return refuse(MxtReject::kNonFinite);
  for (const MxtMonitor& m : p.monitor) {
    if (!detail::finiteBlock(m.recv_type, m.data)) return refuse(MxtReject::kNonFinite);
  }
  out = p;
  if (why != nullptr) *why = MxtReject::kNone;
  return Status::kOk;
}

// ---------------------------------------------------------------------------------------------
// Structural flags ↔ inverse-kinematics branch (pose mode).

/// FLG1 bits.
inline constexpr std::uint32_t kFlagRight = 4U;    ///< the wrist centre in front of the J1 axis
inline constexpr std::uint32_t kFlagAbove = 2U;    ///< elbow above the line shoulder → wrist centre
inline constexpr std::uint32_t kFlagNonFlip = 1U;  ///< J5 ≥ 0

namespace detail {

// FLG1 and FLG2 of joints q whose flange pose T is already known.
template <class Scalar>
inline void flagsOf(const kinematics::OpwParams<Scalar>& p, const kinematics::JointVector<Scalar>& q,
                    const core::Isometry3<Scalar>& T, std::uint32_t& flg1, std::uint32_t& flg2) noexcept {
  const std::array<Scalar, 6> th = kinematics::detail::modelAngles(p, q);
  const core::Vector3<Scalar> C = T.translation() - p.c4 * T.linear().col(2);  // wrist centre
  const Scalar front = C.x() * std::cos(th[0]) + C.y() * std::sin(th[0]);
  // Upper arm along z at θ2 = 0, forearm (a2, c3) turned by θ2 + θ3: the forearm's turn relative
  // to the upper arm is θ3 + atan2(a2, c3); "above" for a turn towards the front (positive).
  const Scalar elbow = th[2] + std::atan2(p.a2, p.c3);
  std::uint32_t f = 0;
  if (front >= 0) f |= kFlagRight;
  if (std::sin(elbow) >= 0) f |= kFlagAbove;
  if (std::remainder(th[4], Scalar(2 * std::numbers::pi)) >= 0) f |= kFlagNonFlip;
  std::uint32_t turns = 0;
  for (int i = 0; i < 6; ++i) {
    const long k = std::lround(std::floor((q(i) + Scalar(std::numbers::pi)) / Scalar(2 * std::numbers::pi)));
    turns |= (static_cast<std::uint32_t>(k) & 0xFU) << (4U * static_cast<unsigned>(i));
  }
  flg1 = f;
  flg2 = turns;
}

}  // namespace detail

/// The structural flags of a joint configuration, by their geometric definitions: *right* when the
/// wrist centre lies in front of the J1 axis in the arm's vertical plane (the direction θ1 points
/// to), *above* when the forearm turns away from the front as seen from the upper arm (a function
/// of θ3 and the elbow offset only: the OPW elbow branch), *non-flip* when the model angle θ5 ≥ 0.
/// The controller's usual home flags, 7 (right, above, non-flip), are those of the arm folded
/// forward (J2 = 0, J3 = 90°, J5 = 90°). FLG2 holds, per joint, the number of whole turns of the
/// angle beyond (−π, π] as a signed nibble (J1 in bits 0–3, J6 in bits 20–23).
/// @param p arm geometry (model angles θ = sign·q − offset)
/// @param q joint angles [rad]
/// @param[out] flg1 FLG1
/// @param[out] flg2 FLG2
/// @return `kNonFiniteInput` for NaN joints
template <class Scalar>
[[nodiscard]] inline Status structuralFlags(const kinematics::OpwParams<Scalar>& p,
                                            const kinematics::JointVector<Scalar>& q, std::uint32_t& flg1,
                                            std::uint32_t& flg2) noexcept {
  core::Isometry3<Scalar> T;
  if (const Status s = kinematics::forward(p, q, T); s != Status::kOk) return s;
  detail::flagsOf(p, q, T, flg1, flg2);
  return Status::kOk;
}

/// The pose block of a joint configuration: flange pose [mm, rad] and structural flags.
/// @param p arm geometry
/// @param q joint angles [rad]
/// @param[out] pose the block; untouched unless `kOk`
/// @return `kNonFiniteInput` for NaN joints
template <class Scalar>
[[nodiscard]] inline Status poseOfJoints(const kinematics::OpwParams<Scalar>& p,
                                         const kinematics::JointVector<Scalar>& q, MxtPose& pose) noexcept {
  core::Isometry3<Scalar> T;
  if (const Status s = kinematics::forward(p, q, T); s != Status::kOk) return s;
  std::uint32_t f1 = 0, f2 = 0;
  detail::flagsOf(p, q, T, f1, f2);
  const auto& R = T.linear();
  MxtPose out;
  for (int i = 0; i < 3; ++i)
    out.xyz[static_cast<std::size_t>(i)] = static_cast<float>(T.translation()(i) * 1000);
  const core::Vector3<Scalar> abc = core::toRollPitchYaw(R);
  for (int i = 0; i < 3; ++i) out.abc[static_cast<std::size_t>(i)] = static_cast<float>(abc(i));
  out.flg1 = f1;
  out.flg2 = f2;
  pose = out;
  return Status::kOk;
}

/// The joint configuration a pose block names: the OPW branch whose structural flags equal FLG1,
/// with the turns of FLG2 applied. This is what the controller does with a pose-mode command.
/// @param p arm geometry
/// @param pose the block (flange pose [mm, rad], flags)
/// @param[out] q joint angles [rad]; untouched unless `kOk`
/// @return `kNonFiniteInput`, `kUnreachable` (no branch reaches the pose), `kNoSolutionInLimits`
///         (no reaching branch has these flags)
template <class Scalar>
[[nodiscard]] inline Status jointsOfPose(const kinematics::OpwParams<Scalar>& p, const MxtPose& pose,
                                         kinematics::JointVector<Scalar>& q) noexcept {
  for (float v : pose.xyz) {
    if (!std::isfinite(v)) return Status::kNonFiniteInput;
  }
  for (float v : pose.abc) {
    if (!std::isfinite(v)) return Status::kNonFiniteInput;
  }
  core::Isometry3<Scalar> T = core::Isometry3<Scalar>::Identity();
  T.linear() = core::fromRollPitchYaw(Scalar(pose.abc[0]), Scalar(pose.abc[1]), Scalar(pose.abc[2]));
  T.translation() << Scalar(pose.xyz[0]) / 1000, Scalar(pose.xyz[1]) / 1000, Scalar(pose.xyz[2]) / 1000;
  kinematics::OpwSolutions<Scalar> sol;
  if (const Status s = kinematics::inverse(p, T, sol); s != Status::kOk) return s;
  for (std::size_t b = 0; b < 8; ++b) {
    if (!sol.valid[b]) continue;
    std::uint32_t f1 = 0, f2 = 0;
    detail::flagsOf(p, sol.q[b], T, f1, f2);  // every valid branch reaches T
    if (f1 != (pose.flg1 & 7U)) continue;
    kinematics::JointVector<Scalar> out = sol.q[b];
    for (int i = 0; i < 6; ++i) {
      const std::uint32_t nib = (pose.flg2 >> (4U * static_cast<unsigned>(i))) & 0xFU;
      const int turns = nib >= 8U ? static_cast<int>(nib) - 16 : static_cast<int>(nib);
      out(i) += Scalar(2 * std::numbers::pi) * Scalar(turns);
    }
    q = out;
    return Status::kOk;
  }
  return Status::kNoSolutionInLimits;
}

}  // namespace fulcrum::drivers
