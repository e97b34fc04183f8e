/// @file
/// The teleoperation link's messages and its safety state: fixed-size command (master → slave) and
/// report (slave → master) payloads with clutch and emergency stop in every packet, a typed sealed
/// endpoint that also rejects stale and future-dated messages, and the watchdog tiers on link loss —
/// hold the last command, then freeze the slave and fade the master's force, then disengage until
/// the operator re-clutches. Never an automatic retraction. All loop code: noexcept, allocation-free.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include <Eigen/Core>

#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/status.hpp"
#include "fulcrum/core/wire.hpp"
#include "fulcrum/net/secure_channel.hpp"

namespace fulcrum::net {

/// Master → slave, once per master cycle.
struct CommandMessage {
  std::uint64_t stamp = 0;  ///< the master's cycle counter (echoed back)
  double time = 0.0;        ///< master clock when sent [s] (a clock both ends share)
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< commanded tool-tip position [m]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< its velocity [m/s]
  double grip = 0.0;                                   ///< jaw command [rad]
  bool clutch = false;                                 ///< the operator's clutch pedal is pressed
  bool estop = false;                                  ///< emergency stop pressed on the master console
};

/// Slave → master, once per slave cycle.
struct ReportMessage {
  std::uint64_t echo = 0;                              ///< stamp of the newest command the slave applied
  double time = 0.0;                                   ///< slave clock when measured [s]
  Eigen::Vector3d force = Eigen::Vector3d::Zero();     ///< measured tool force [N]
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< measured tool-tip position [m]
  std::uint8_t state = 0;                              ///< the slave's `LinkState`
  bool estop = false;                                  ///< emergency stop active on the slave side
};

/// Payload kinds in the sealed header.
enum class MessageKind : std::uint8_t {
  kCommand = 1,  ///< `CommandMessage`
  kReport = 2,   ///< `ReportMessage`
};

/// Fixed little-endian encodings (`static constexpr kSize` bytes, `encode`, `decode`) through `core::wire`.
template <class M>
struct Wire;

/// `CommandMessage` on the wire: stamp, time, 3+3 doubles, grip, flags (bit 0 clutch, bit 1 estop).
template <>
struct Wire<CommandMessage> {
  static constexpr std::size_t kSize = 8 + 8 + 48 + 8 + 1;     ///< bytes
  static constexpr MessageKind kKind = MessageKind::kCommand;  ///< header kind
  /// @param m message
  /// @param out kSize bytes
  static void encode(const CommandMessage& m, std::uint8_t* out) noexcept {
    core::wire::putU64(out, m.stamp);
    core::wire::putF64(out + 8, m.time);
    core::wire::putF64(out + 16, m.position);
    core::wire::putF64(out + 40, m.velocity);
    core::wire::putF64(out + 64, m.grip);
    out[72] = static_cast<std::uint8_t>((m.clutch ? 1 : 0) | (m.estop ? 2 : 0));
  }
  /// @param in kSize bytes
  /// @param[out] m message; untouched unless `kOk`
  /// @return `kMalformed` (unknown flag bits), `kNonFiniteInput`
  [[nodiscard]] static core::Status decode(const std::uint8_t* in, CommandMessage& m) noexcept {
    CommandMessage c;
    c.stamp = core::wire::getU64(in);
    c.time = core::wire::getF64(in + 8);
    core::wire::getF64(in + 16, c.position);
    core::wire::getF64(in + 40, c.velocity);
    c.grip = core::wire::getF64(in + 64);
    if ((in[72] & ~3U) != 0) return core::Status::kMalformed;
    c.clutch = (in[72] & 1U) != 0;
    c.estop = (in[72] & 2U) != 0;
    if (!std::isfinite(c.time) || !c.position.allFinite() || !c.velocity.allFinite() ||
        !std::isfinite(c.grip))
      return core::Status::kNonFiniteInput;
    m = c;
    return core::Status::kOk;
  }
};

/// `ReportMessage` on the wire: echo, time, 3+3 doubles, state, flags (bit 0 estop).
template <>
struct Wire<ReportMessage> {
  static constexpr std::size_t kSize = 8 + 8 + 48 + 1 + 1;    ///< bytes
  static constexpr MessageKind kKind = MessageKind::kReport;  ///< header kind
  /// @param m message
  /// @param out kSize bytes
  static void encode(const ReportMessage& m, std::uint8_t* out) noexcept {
    core::wire::putU64(out, m.echo);
    core::wire::putF64(out + 8, m.time);
    core::wire::putF64(out + 16, m.force);
    core::wire::putF64(out + 40, m.position);
    out[64] = m.state;
    out[65] = m.estop ? 1 : 0;
  }
  /// @param in kSize bytes
  /// @param[out] m message; untouched unless `kOk`
  /// @return `kMalformed` (unknown state or flag), `kNonFiniteInput`
  [[nodiscard]] static core::Status decode(const std::uint8_t* in, ReportMessage& m) noexcept {
    ReportMessage r;
    r.echo = core::wire::getU64(in);
    r.time = core::wire::getF64(in + 8);
    core::wire::getF64(in + 16, r.force);
    core::wire::getF64(in + 40, r.position);
    r.state = in[64];
    if (r.state > 4 || in[65] > 1) return core::Status::kMalformed;
    r.estop = in[65] != 0;
    if (!std::isfinite(r.time) || !r.force.allFinite() || !r.position.allFinite())
      return core::Status::kNonFiniteInput;
    m = r;
    return core::Status::kOk;
  }
};

/// Content checks at the receiving endpoint.
struct EndpointOptions {
  double max_age = 0.5;       ///< a message older than this [s] (by its time field) is stale
  double max_future = 0.005;  ///< a message dated later than now + this [s] is refused (clock skew allowance)
};

/// What an endpoint has refused beyond the opener's counters.
struct EndpointCounters {
  std::uint64_t invalid_content = 0;  ///< authentic but malformed or non-finite content
  std::uint64_t stale = 0;            ///< authentic but older than `max_age`
  std::uint64_t future = 0;           ///< authentic but dated in the future
  std::uint64_t wrong_size = 0;       ///< not opened: the wrong length for this endpoint's messages
};

/// One end of the link: seals `Out` messages and opens `In` messages (typed, checked). Setup
/// derives the two direction keys; `send` and `receive` are noexcept and allocation-free.
/// @tparam Out the message this end sends
/// @tparam In the message it receives
template <class Out, class In>
class LinkEndpoint {
 public:
  static constexpr std::size_t kSendSize = PacketLayout::sealedSize(Wire<Out>::kSize);  ///< sealed bytes sent
  static constexpr std::size_t kReceiveSize =
      PacketLayout::sealedSize(Wire<In>::kSize);  ///< sealed bytes expected

  /// @param link_key long-term key shared by both ends
  /// @param session session number (fresh per connection)
  /// @param options content checks
  /// @throws InvalidInput for non-positive `max_age` or negative `max_future`
  LinkEndpoint(const Key& link_key, std::uint32_t session, EndpointOptions options = {})
      : sealer_(deriveDirectionKey(link_key, session, outgoing()), outgoing()),
        opener_(deriveDirectionKey(link_key, session, incoming()), incoming()),
        options_(options) {
    if (!(options.max_age > 0.0) || !std::isfinite(options.max_age))
      throw InvalidInput("max_age", "must be positive and finite");
    if (!(options.max_future >= 0.0) || !std::isfinite(options.max_future))
      throw InvalidInput("max_future", "must be non-negative and finite");
  }

  /// Seals `m` into `out` (at least `kSendSize` bytes).
  /// @param m the message
  /// @param out buffer
  /// @param capacity its size
  /// @param[out] written bytes to send
  /// @return `kCapacityExceeded`
  [[nodiscard]] core::Status send(const Out& m, std::uint8_t* out, std::size_t capacity, std::size_t& written) noexcept {
    std::array<std::uint8_t, Wire<Out>::kSize> plain{};
    Wire<Out>::encode(m, plain.data());
    return sealer_.seal(static_cast<std::uint8_t>(Wire<Out>::kKind), plain.data(), plain.size(), out,
                        capacity, written);
  }

  /// Opens, authenticates, decodes and checks a received packet.
  /// @param packet received bytes
  /// @param size their number
  /// @param now this end's clock [s]
  /// @param[out] m the message; untouched unless `kOk`
  /// @return the opener's rejections, `kMalformed` (wrong kind or size, bad content), `kNonFiniteInput`
  ///         (non-finite content, or a non-finite `now`: then nothing is opened or counted),
  ///         `kStale` (older than max_age), `kInvalidArgument` (from the future)
  [[nodiscard]] core::Status receive(const std::uint8_t* packet, std::size_t size, double now, In& m) noexcept {
    // A clock that is not finite makes both freshness comparisons false: refused before the
    // packet is opened, so its sequence number is not spent either.
    if (!std::isfinite(now)) return core::Status::kNonFiniteInput;
    if (size != kReceiveSize) {
      ++counters_.wrong_size;  // not opened: the length alone says it is not ours
      return core::Status::kMalformed;
    }
    std::array<std::uint8_t, Wire<In>::kSize> plain{};
    std::size_t n = 0;
    std::uint8_t kind = 0;
    std::uint64_t seq = 0;
    const core::Status s = opener_.open(packet, size, plain.data(), plain.size(), n, kind, seq);
    if (s != core::Status::kOk) return s;
    if (kind != static_cast<std::uint8_t>(Wire<In>::kKind) || n != Wire<In>::kSize) {
      ++counters_.invalid_content;
      return core::Status::kMalformed;
    }
    In decoded;
    const core::Status d = Wire<In>::decode(plain.data(), decoded);
    if (d != core::Status::kOk) {
      ++counters_.invalid_content;
      return d;
    }
    if (decoded.time > now + options_.max_future) {
      ++counters_.future;
      return core::Status::kInvalidArgument;
    }
    if (decoded.time < now - options_.max_age) {
      ++counters_.stale;
      return core::Status::kStale;
    }
    m = decoded;
    return core::Status::kOk;
  }

  /// The opener's counters (accepted, malformed, authentication failures, replays).
  [[nodiscard]] const OpenerCounters& openerCounters() const noexcept { return opener_.counters(); }
  /// Refusals beyond the opener's: content, age, length.
  [[nodiscard]] const EndpointCounters& counters() const noexcept { return counters_; }

 private:
  static constexpr Direction outgoing() noexcept {
    return Wire<Out>::kKind == MessageKind::kCommand ? Direction::kMasterToSlave : Direction::kSlaveToMaster;
  }
  static constexpr Direction incoming() noexcept {
    return Wire<In>::kKind == MessageKind::kCommand ? Direction::kMasterToSlave : Direction::kSlaveToMaster;
  }

  PacketSealer sealer_;
  PacketOpener opener_;
  EndpointOptions options_;
  EndpointCounters counters_;
};

/// The master's end: sends commands, receives reports.
using MasterEndpoint = LinkEndpoint<CommandMessage, ReportMessage>;
/// The slave's end: sends reports, receives commands.
using SlaveEndpoint = LinkEndpoint<ReportMessage, CommandMessage>;

/// The link's safety state on either end.
enum class LinkState : std::uint8_t {
  kDisengaged = 0,     ///< not teleoperating: the slave holds its position, the master displays no force
  kEngaged = 1,        ///< fresh packets: the slave follows, the master displays force
  kHolding = 2,        ///< packets missing for ≤ `hold`: the last command / force is held
  kFrozen = 3,         ///< silence beyond `hold`: the slave holds where it is, the master force fades to zero
  kEmergencyStop = 4,  ///< latched until the stop is released and the operator re-clutches
};

/// Watchdog timing.
struct WatchdogOptions {
  double period = 1e-3;  ///< the expected packet period [s]; silence beyond 1.5 periods is `kHolding`
  double hold = 0.010;   ///< hold the last command this long [s]
  double fade = 0.075;  ///< then fade the master force to zero over this long [s] (50–100 ms) and disengage
};

/// The watchdog tiers. Feed it every authentic, fresh packet (`packet`) and the clutch and stop
/// inputs; `update(now)` gives the state. Engaging needs a clutch *press* (released → pressed) while
/// the link is alive and no stop is active; a lost link, once frozen, always runs to disengaged (the
/// operator has moved meanwhile), and only a new clutch press re-engages.
class LinkWatchdog {
 public:
  /// @param options timing
  /// @throws InvalidInput for non-positive times, or a fade outside [50, 100] ms
  explicit LinkWatchdog(WatchdogOptions options = {}) : options_(options) {
    if (!(options.period > 0.0) || !(options.hold > 0.0) || !std::isfinite(options.hold))
      throw InvalidInput("watchdog", "period and hold must be positive");
    if (!(options.fade >= 0.05 && options.fade <= 0.1))
      throw InvalidInput("fade", "must be within [0.05, 0.1] s");
  }

  /// An authentic, fresh packet arrived at `now`.
  /// @param now [s]
  void packet(double now) noexcept {
    if (!std::isfinite(now)) return;
    last_packet_ = now;
    alive_ = true;
  }
  /// The clutch input (the pedal on the master; the command's flag on the slave).
  /// @param pressed the pedal state
  void clutch(bool pressed) noexcept {
    if (pressed && !clutch_) press_pending_ = true;
    if (!pressed) press_pending_ = false;
    clutch_ = pressed;
  }
  /// The emergency-stop input (either console's button, or the peer's flag).
  /// @param pressed the stop state
  void emergencyStop(bool pressed) noexcept {
    estop_input_ = pressed;
    if (pressed) {
      state_ = LinkState::kEmergencyStop;
      press_pending_ = false;
    }
  }

  /// Advances the tiers to `now` and returns the state.
  /// @param now [s] (non-decreasing)
  LinkState update(double now) noexcept {
    if (!std::isfinite(now)) return state_;
    const double silence = alive_ ? now - last_packet_ : 1e300;
    const bool fresh = silence <= options_.hold;
    switch (state_) {
      case LinkState::kEmergencyStop:
        if (!estop_input_ && !clutch_) state_ = LinkState::kDisengaged;  // released, and the pedal let go
        break;
      case LinkState::kDisengaged:
        if (press_pending_ && clutch_ && fresh && !estop_input_) {
          state_ = LinkState::kEngaged;
          press_pending_ = false;
        }
        break;
      case LinkState::kEngaged:
      case LinkState::kHolding:
        if (!clutch_) {
          state_ = LinkState::kDisengaged;
        } else if (silence > options_.hold) {
          state_ = LinkState::kFrozen;
          frozen_at_ = last_packet_ + options_.hold;
        } else {
          state_ = silence > 1.5 * options_.period ? LinkState::kHolding : LinkState::kEngaged;
        }
        break;
      case LinkState::kFrozen:
        if (now >= frozen_at_ + options_.fade) {
          state_ = LinkState::kDisengaged;
          press_pending_ = false;  // a press during the freeze does not count
        }
        break;
    }
    now_ = now;
    return state_;
  }

  /// The factor on the master's displayed force: 1 engaged or holding, falling linearly to 0 over
  /// the fade once frozen, 0 disengaged or stopped.
  [[nodiscard]] double forceScale() const noexcept {
    switch (state_) {
      case LinkState::kEngaged:
      case LinkState::kHolding:
        return 1.0;
      case LinkState::kFrozen:
        return std::clamp(1.0 - (now_ - frozen_at_) / options_.fade, 0.0, 1.0);
      default:
        return 0.0;
    }
  }
  /// True when the slave should follow commands (engaged or holding).
  [[nodiscard]] bool following() const noexcept {
    return state_ == LinkState::kEngaged || state_ == LinkState::kHolding;
  }
  /// The state after the last `update`.
  [[nodiscard]] LinkState state() const noexcept { return state_; }
  /// The options.
  [[nodiscard]] const WatchdogOptions& options() const noexcept { return options_; }

 private:
  WatchdogOptions options_;
  LinkState state_ = LinkState::kDisengaged;
  double last_packet_ = 0.0, frozen_at_ = 0.0, now_ = 0.0;
  bool alive_ = false, clutch_ = false, press_pending_ = false, estop_input_ = false;
};

/// The slave's position set-point under the watchdog: the command while following; otherwise the
/// position the slave had when it stopped following, held until it follows again — a frozen or
/// disengaged slave stays where it is (never an automatic retraction). noexcept, allocation-free.
class SlaveSetpoint {
 public:
  /// One slave cycle.
  /// @param following `LinkWatchdog::following()` this cycle
  /// @param command the newest command position [m]
  /// @param measured the slave's measured position [m]
  /// @return the position to servo to [m]
  const Eigen::Vector3d& update(bool following, const Eigen::Vector3d& command,
                                const Eigen::Vector3d& measured) noexcept {
    if (following) {
      if (command.allFinite()) setpoint_ = command;
      holding_ = false;
    } else if (!holding_) {
      if (measured.allFinite()) setpoint_ = measured;
      holding_ = true;
    }
    return setpoint_;
  }
  /// True while the set-point is held.
  [[nodiscard]] bool holding() const noexcept { return holding_; }

 private:
  Eigen::Vector3d setpoint_ = Eigen::Vector3d::Zero();
  bool holding_ = false;  // the first cycle that does not follow latches the measured position
};

}  // namespace fulcrum::net
