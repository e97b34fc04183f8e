/// @file
/// A 1 kHz bilateral teleoperation simulation along the tool axis, to compare force-feedback schemes
/// over delayed, lossy links: a master (haptic device held by a human-arm model, force saturation),
/// a position-controlled slave with a noisy force sensor, a tissue (Kelvin–Voigt, or the two-stage
/// incision model with the fem module's contact stiffness), and two seeded `DelayChannel`s.
/// Scenarios: palpation, a stiffness step, a beating surface, an incision. Setup-time code (it records
/// traces); every component it steps is loop code.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/status.hpp"
#include "fulcrum/haptics/baselines.hpp"
#include "fulcrum/haptics/compensator.hpp"
#include "fulcrum/haptics/contact_model.hpp"
#include "fulcrum/haptics/force_predictor.hpp"
#include "fulcrum/haptics/passivity.hpp"
#include "fulcrum/sim/delay_channel.hpp"

namespace fulcrum::sim {

/// What the operator does with the tissue.
enum class TeleopScenario : std::uint8_t {
  kPalpation,       ///< three presses at 0.5 Hz into a Kelvin–Voigt tissue
  kStiffnessStep,   ///< palpation; the tissue's stiffness steps by `step_factor` half-way
  kBeatingSurface,  ///< palpation of a surface moving ±`beat_amplitude` at `beat_hz`
  kIncision,        ///< a slow push through the rupture threshold, cutting, withdrawal
  kTear,            ///< palpation; in the second press the tissue tears: k → `tear_factor`·k once the force reaches `tear_force`
};

/// The true tissue's law in the palpation scenarios (the local model does not know it).
enum class TissueLaw : std::uint8_t {
  kKelvinVoigt,   ///< f = k·δ + c·δ̇
  kExponential,   ///< f = a·(e^{bδ} − 1) + c·δ̇, stiffening; a such that f(6 mm) = k·6 mm
  kHuntCrossley,  ///< f = k·δ₀·(δ/δ₀)ⁿ·(1 + λ·δ̇), δ₀ = 6 mm
};

/// How the master displays force.
enum class FeedbackMethod : std::uint8_t {
  kCompensated,    ///< `haptics::DelayCompensator` on a local model, then the passivity layer (ours)
  kRaw,            ///< the newest delayed measurement
  kLowPass,        ///< raw, first-order low-pass filtered
  kWaveVariables,  ///< Niemeyer–Slotine wave variables (velocity-commanded slave)
  kPassivityOnly,  ///< raw through the passivity layer
};

/// The method's short name ("ours", "raw", "low-pass", "wave", "passivity").
[[nodiscard]] constexpr const char* methodName(FeedbackMethod m) noexcept {
  switch (m) {
    case FeedbackMethod::kCompensated:
      return "ours";
    case FeedbackMethod::kRaw:
      return "raw";
    case FeedbackMethod::kLowPass:
      return "low-pass";
    case FeedbackMethod::kWaveVariables:
      return "wave";
    case FeedbackMethod::kPassivityOnly:
      return "passivity";
  }
  return "?";
}

/// The operator's arm on the device: a mass pulled by a spring–damper towards the intended position.
struct HumanArm {
  double mass = 0.6;        ///< hand, arm share and device [kg]
  double stiffness = 1000;  ///< arm stiffness towards the intent [N/m]
  double damping = 25;      ///< arm damping [N·s/m]
};

/// The haptic device (PHANToM class).
struct MasterDevice {
  double saturation = 8.5;  ///< peak force [N]
  /// Physical damping [N·s/m]. With Δt = 1 ms it bounds the stiffness a virtual wall can render
  /// passively to 2b/Δt = 800 N/m (Colgate's condition); stiffer tissue relies on the hand's damping.
  double damping = 0.4;
  /// The stiffest wall it renders stably at 1 kHz [N/m] (a PHANToM 1.5: ~800). Stiffer tissue is
  /// scaled down: every method's displayed force is multiplied by min(1, this / k₀), k₀ the tissue's
  /// (initial) stiffness — the force scale an operator sets for the tissue in front of them.
  double renderable_stiffness = 800;
};

/// The slave robot.
struct SlaveRobot {
  double bandwidth_hz = 15;    ///< position-control bandwidth (critically damped) [Hz]
  double sensor_noise = 0.02;  ///< force-sensor noise, standard deviation [N]
};

/// The link's impairments (each direction gets half the round trip).
struct NetworkConditions {
  double round_trip = 0.0;     ///< [s]
  double jitter = 0.0;         ///< relative delay variation (0.2: ±20 %)
  double loss = 0.0;           ///< Bernoulli loss per packet and direction
  bool outage = false;         ///< one outage of `outage_length` at `outage_start` (both directions)
  double outage_start = 3.0;   ///< [s]
  double outage_length = 0.2;  ///< [s]
};

/// One simulation's set-up.
struct TeleopOptions {
  TeleopScenario scenario = TeleopScenario::kPalpation;  ///< what the operator does
  FeedbackMethod method = FeedbackMethod::kCompensated;  ///< how force is displayed
  NetworkConditions network;                             ///< the link
  std::uint64_t seed = 1;  ///< channels, sensor noise, the operator's depth and pace
  double period = 1e-3;    ///< the loop's cycle [s]
  HumanArm arm;            ///< the operator
  MasterDevice device;     ///< the haptic device
  SlaveRobot slave;        ///< the slave
  double tissue_stiffness =
      1000;  ///< Kelvin–Voigt stiffness [N/m] (incision: the normal of K* when `incision_stiffness` is zero)
  double tissue_damping = 2.0;     ///< Kelvin–Voigt and exponential damping [N·s/m]
  TissueLaw tissue_law = TissueLaw::kKelvinVoigt;  ///< the true law (palpation scenarios)
  double exponential_rate = 300.0;  ///< exponential law: b [1/m]
  double hunt_crossley_exponent = 1.5;  ///< Hunt–Crossley law: n
  double hunt_crossley_damping = 1.0;   ///< Hunt–Crossley law: λ [s/m]
  /// The true surface's offset from where the local model first puts it (0) [m], positive deeper.
  double surface_offset = 0.0;
  double tear_force = 2.0;   ///< tear: the force at which the tissue tears in the second press [N]
  double tear_factor = 0.5;  ///< tear: the stiffness after the tear / before
  double step_factor = 1.5;        ///< stiffness step: k → factor·k at half time
  double beat_amplitude = 1.5e-3;  ///< beating surface: ± amplitude [m] (3 mm peak to peak)
  double beat_hz = 1.2;            ///< beating frequency [Hz]
  /// Incision: the contact node's condensed stiffness K* from the fem module (3×3 [N/m]); zero means
  /// isotropic `tissue_stiffness`.
  Eigen::Matrix3d incision_stiffness = Eigen::Matrix3d::Zero();
  double rupture_force = 2.5;                               ///< incision: rupture threshold [N]
  haptics::IncisionForceParams<double> cutting{150.0, 4000.0, 0.0};  ///< incision: ε, τ, m g of eq. (23)
  /// The local palpation model's prior relative stiffness error (k̂ = (1 + e)·k): identified on
  /// another specimen; it adapts k̂, ĉ on line from the slave's reports.
  double model_error = -0.2;
  /// The local palpation model's law and how it learns (surface re-location, change detection); its
  /// prior is `model_error` off in stiffness, 2 N·s/m of damping, exponent 1, the surface at 0.
  haptics::ContactLaw model_law = haptics::ContactLaw::kKelvinVoigt;
  haptics::ContactAdaptationOptions contact{.exponent_sd = 0.3};  ///< the exponent adapts too (stiffening tissue)
  /// The incision model's relative error in K* and ε (it does not adapt): identified by the batch
  /// fit on the same tissue type (within 2 % in the identification test; 5 % assumed here).
  double incision_model_error = -0.05;
  double lowpass_cutoff_hz = 3.0;  ///< low-pass baseline cut-off [Hz]
  double wave_impedance =
      30.0;  ///< wave-variable impedance b [N·s/m] (30: the stiffest feel that stays stable here)
  /// Wave filtering: both ends low-pass the arriving wave at this cut-off [Hz] (a first-order filter
  /// on a wave keeps the channel passive and damps the reflections a position-controlled slave and a
  /// one-cycle-late master would otherwise bounce between them; Niemeyer and Slotine).
  double wave_filter_hz = 10.0;
  /// Ours: the compensator. The local model's structured adaptation (surface, stiffness, exponent)
  /// does the correcting, so the additive correction is off (`max_correction` 0); with it on, its
  /// delayed servo-lag bias adds energy (docs/haptics.md).
  haptics::CompensatorOptions compensator{.max_correction = 0.0};
  haptics::PassivityOptions passivity{};      ///< ours and passivity-only: the passivity layer
};

/// What one simulation recorded, one entry per cycle. Positions along the tool axis, positive into
/// the tissue; forces positive when they push the tool out.
struct TeleopTrace {
  std::vector<double> time;       ///< [s]
  std::vector<double> x_master;   ///< master (hand) position [m]
  std::vector<double> v_master;   ///< master velocity [m/s]
  std::vector<double> x_slave;    ///< slave position [m]
  std::vector<double> f_display;  ///< force displayed to the hand, after saturation [N]
  std::vector<double> f_tissue;   ///< true tissue force on the slave [N]
  std::vector<double> surface;    ///< surface position [m]
  std::vector<double> stiffness;  ///< true Kelvin–Voigt stiffness [N/m] (0 in an incision)
  double round_trip = 0.0;        ///< the nominal round trip [s]
  double force_scale = 1.0;       ///< displayed force / environment force (the device's stiffness limit)
  bool linear_tissue = true;      ///< Kelvin–Voigt truth: `stiffness` is the true k
  double event_time = std::numeric_limits<double>::quiet_NaN();  ///< when the tissue tore [s] (NaN: it did not)
  long model_changes = 0;         ///< ours: change detections of the local model
  long model_relocations = 0;     ///< ours: surface re-locations of the local model
};

/// A run against the same run without delay.
struct TeleopMetrics {
  double force_rmse = 0.0;  ///< RMS of displayed − undelayed displayed force [N]
  /// Perceived stiffness / the true stiffness as rendered (force_scale·k): the regression slope of
  /// displayed force on the master's indentation. NaN for an incision.
  double stiffness_ratio = 0.0;
  double peak_ratio = 0.0;      ///< peak tissue force / the undelayed run's
  double position_error = 0.0;  ///< RMS of slave − master position delayed by the one-way delay [m]
  double drift = 0.0;           ///< |slave − master| over the final rest phase [m]
  double hf_rms = 0.0;          ///< RMS of the displayed force above ~10 Hz [N]
  double hf_ratio = 0.0;        ///< hf_rms / the undelayed run's (stable: ≤ 2)
  double channel_energy = 0.0;  ///< net work of the displayed force on the hand [J] (> 0: active)
  /// The net energy the display gave the hand (channel_energy) over the undelayed run's loading work
  /// (Σ max(0, f·ẋ)·Δt: what the hand put into the display while pressing); ≤ 0.05: the display
  /// gives back at most 5 % more than it took. (A moving surface does work of its own: there the
  /// undelayed run's value is the reference.)
  double energy_ratio = 0.0;
  /// The largest |displayed force| while the master is more than 0.5 mm outside the true surface [N].
  double free_air_force = 0.0;
  /// Time from the tear until the displayed force stays within 20 % (+ 0.05 N) of the undelayed
  /// display for 50 ms [s]; NaN without a tear, the remaining run if never.
  double tear_time = std::numeric_limits<double>::quiet_NaN();
};

namespace detail {

// The master's command to the local models: position and velocity along the axis, and the time.
struct TeleopCommand {
  double x = 0.0, v = 0.0, t = 0.0;
};

// A known periodic surface motion (the beating surface; zero amplitude otherwise): the local model
// knows it, as one learned from earlier beats would, and sees positions relative to it.
struct SurfaceMotion {
  double amplitude = 0.0, omega = 0.0;
  [[nodiscard]] double at(double t) const noexcept { return amplitude * std::sin(omega * t); }
  [[nodiscard]] double rate(double t) const noexcept { return amplitude * omega * std::cos(omega * t); }
};

// The incision predictor on the tool axis: the blade at z = −x, the surface z = 0, normal +z.
class AxialIncisionModel {
 public:
  using Command = TeleopCommand;
  using Force = Eigen::Matrix<double, 1, 1>;
  explicit AxialIncisionModel(const haptics::IncisionPredictorParams& p) : predictor_(p) {}
  [[nodiscard]] core::Status predict(const Command& c, Force& f) noexcept {
    haptics::BladeState b;
    b.position = Eigen::Vector3d(0.0, 0.0, -c.x);
    b.velocity = Eigen::Vector3d(0.0, 0.0, -c.v);
    Eigen::Vector3d force;
    const core::Status s = predictor_.predict(b, force);
    if (s != core::Status::kOk) return s;
    f(0) = force.z();
    return core::Status::kOk;
  }

 private:
  haptics::IncisionForcePredictor predictor_;
};

// Either local model behind one ForceModel: the adaptive contact model (positions relative to the
// known surface motion) or the incision predictor.
class TeleopModel {
 public:
  using Command = TeleopCommand;
  using Force = Eigen::Matrix<double, 1, 1>;
  TeleopModel(const haptics::AdaptiveContactModel& contact, SurfaceMotion motion)
      : contact_(contact), motion_(motion), incision_(haptics::IncisionPredictorParams{}), is_incision_(false) {}
  TeleopModel(const haptics::AdaptiveContactModel& contact, const haptics::IncisionPredictorParams& p)
      : contact_(contact), incision_(p), is_incision_(true) {}
  [[nodiscard]] core::Status predict(const Command& c, Force& f) noexcept {
    if (is_incision_) return incision_.predict(c, f);
    return contact_.predict(relative(c.x, c.v, c.t), f);
  }
  // A slave report (position x, velocity v at time t, measured force f); true when the contact
  // model detected a change and re-based.
  bool adapt(double x, double v, double t, double f) noexcept {
    if (is_incision_) return false;
    haptics::ContactUpdate what{};
    return contact_.report(relative(x, v, t), f, what) == core::Status::kThresholdReached;
  }
  [[nodiscard]] const haptics::AdaptiveContactModel& contact() const noexcept { return contact_; }

 private:
  [[nodiscard]] haptics::ContactCommand relative(double x, double v, double t) const noexcept {
    return {x - motion_.at(t), v - motion_.rate(t)};
  }
  haptics::AdaptiveContactModel contact_;
  SurfaceMotion motion_;
  AxialIncisionModel incision_;
  bool is_incision_;
};

struct ForwardPacket {
  std::uint64_t stamp = 0;
  double x = 0.0, v = 0.0, wave = 0.0;
};
struct BackwardPacket {
  std::uint64_t echo = 0;
  double force = 0.0, x = 0.0, v = 0.0, t = 0.0, wave = 0.0;
};

inline haptics::IncisionPredictorParams incisionParams(const TeleopOptions& o, double scale) {
  haptics::IncisionPredictorParams p;
  const Eigen::Matrix3d k = o.incision_stiffness.isZero()
                                ? Eigen::Matrix3d(Eigen::Matrix3d::Identity() * o.tissue_stiffness)
                                : o.incision_stiffness;
  p.contact_stiffness = scale * k;
  p.contact_damping = o.tissue_damping;
  p.rupture_force = o.rupture_force;
  p.cutting = o.cutting;
  p.cutting.stiffness *= scale;
  return p;
}

}  // namespace detail

/// The operator's intended position x_d(t) and its rate.
struct Intent {
  double x = 0.0;  ///< intended position [m]
  double v = 0.0;  ///< its rate [m/s]
};
/// Duration of a scenario [s] (the last second is a rest out of contact).
[[nodiscard]] inline double scenarioDuration(TeleopScenario s) noexcept {
  return s == TeleopScenario::kIncision ? 9.0 : 7.0;
}
/// The intent. Palpations press from 5 mm above the surface to 6·`depth` mm into it, three presses
/// at 0.5·`rate` Hz, then rest; the incision pushes in at 5·`rate` mm/s to 20 mm, holds until 6 s,
/// withdraws in 2 s, rests. Both fit their scenario's duration for `rate` in [1, 1.2].
/// @param s the scenario
/// @param t time [s]
/// @param depth scale of the palpation depth (1: 6 mm)
/// @param rate scale of the palpation frequency or the incision speed (1: 0.5 Hz, 5 mm/s)
[[nodiscard]] inline Intent scenarioIntent(TeleopScenario s, double t, double depth = 1.0,
                                           double rate = 1.0) noexcept {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  if (s == TeleopScenario::kIncision) {
    const double speed = 5e-3 * rate, t_in = 25e-3 / speed;
    if (t < t_in) return {-5e-3 + speed * t, speed};
    if (t < 6.0) return {20e-3, 0.0};
    if (t < 8.0) return {20e-3 - 12.5e-3 * (t - 6.0), -12.5e-3};
    return {-5e-3, 0.0};
  }
  const double w = kTwoPi * 0.5 * rate, stroke = 5e-3 + 6e-3 * depth;
  if (t >= 3.0 * kTwoPi / w) return {-5e-3, 0.0};
  return {-5e-3 + stroke * 0.5 * (1.0 - std::cos(w * t)), stroke * 0.5 * w * std::sin(w * t)};
}

/// Runs one teleoperation simulation.
/// @param o set-up (validated)
/// @return the trace, one sample per cycle
/// @throws InvalidInput naming an option out of range (non-positive period or stiffness, negative
///         delay, loss outside [0, 1), …)
inline TeleopTrace simulateTeleoperation(const TeleopOptions& o) {
  if (!(o.period > 0.0) || !std::isfinite(o.period))
    throw InvalidInput("period", "must be positive and finite");
  if (!(o.tissue_stiffness > 0.0) || !std::isfinite(o.tissue_stiffness))
    throw InvalidInput("tissue_stiffness", "must be positive and finite");
  if (!(o.tissue_damping >= 0.0) || !std::isfinite(o.tissue_damping))
    throw InvalidInput("tissue_damping", "must be non-negative");
  if (!(o.network.round_trip >= 0.0) || !std::isfinite(o.network.round_trip))
    throw InvalidInput("network.round_trip", "must be non-negative and finite");
  if (!(o.arm.mass > 0.0) || !(o.arm.stiffness >= 0.0) || !(o.arm.damping >= 0.0))
    throw InvalidInput("arm", "mass must be positive, stiffness and damping non-negative");
  if (!(o.device.saturation > 0.0)) throw InvalidInput("device.saturation", "must be positive");
  if (!(o.device.renderable_stiffness > 0.0))
    throw InvalidInput("device.renderable_stiffness", "must be positive");
  if (!(o.slave.bandwidth_hz > 0.0) || !(o.slave.sensor_noise >= 0.0))
    throw InvalidInput("slave", "bandwidth must be positive, noise non-negative");
  if (!(o.model_error > -1.0) || !std::isfinite(o.model_error))
    throw InvalidInput("model_error", "must be > −1");
  if (!(o.incision_model_error > -1.0) || !std::isfinite(o.incision_model_error))
    throw InvalidInput("incision_model_error", "must be > −1");
  if (!(o.exponential_rate > 0.0) || !std::isfinite(o.exponential_rate))
    throw InvalidInput("exponential_rate", "must be positive and finite");
  if (!(o.hunt_crossley_exponent >= 1.0) || !std::isfinite(o.hunt_crossley_exponent) ||
      !(o.hunt_crossley_damping >= 0.0) || !std::isfinite(o.hunt_crossley_damping))
    throw InvalidInput("hunt_crossley", "needs exponent >= 1 and damping >= 0, finite");
  if (!std::isfinite(o.surface_offset) || std::abs(o.surface_offset) > 4e-3)
    throw InvalidInput("surface_offset", "must be finite and within ±4 mm (the operator starts 5 mm above)");
  if (!(o.tear_factor > 0.0) || !std::isfinite(o.tear_factor) || !(o.tear_force > 0.0) || !std::isfinite(o.tear_force))
    throw InvalidInput("tear", "needs a positive, finite force and factor");

  using F1 = Eigen::Matrix<double, 1, 1>;
  const double dt = o.period;
  const auto cycles = static_cast<std::size_t>(std::llround(scenarioDuration(o.scenario) / dt));
  ChannelOptions ch;
  ch.delay = 0.5 * o.network.round_trip;
  ch.jitter = o.network.jitter;
  ch.loss = o.network.loss;
  ch.capacity = 8192;
  ch.seed = 2 * o.seed + 1;
  DelayChannel<detail::ForwardPacket> forward(ch);
  ch.seed = 2 * o.seed + 2;
  DelayChannel<detail::BackwardPacket> backward(ch);
  if (o.network.outage) {
    forward.addOutage(o.network.outage_start, o.network.outage_start + o.network.outage_length);
    backward.addOutage(o.network.outage_start, o.network.outage_start + o.network.outage_length);
  }
  std::mt19937_64 rng(o.seed * 7919 + 17);
  // The operator differs from seed to seed: palpation depth ±15 %, pace +0–20 %.
  std::mt19937_64 operator_rng(o.seed * 104729 + 3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double depth = 0.85 + 0.3 * unit(operator_rng), rate = 1.0 + 0.2 * unit(operator_rng);
  std::normal_distribution<double> noise(
      0.0, std::max(o.slave.sensor_noise, 1e-300));  // σ > 0 required; unused when 0

  const bool incision = o.scenario == TeleopScenario::kIncision;
  const bool beating = o.scenario == TeleopScenario::kBeatingSurface;
  const double amplitude = beating ? o.beat_amplitude : 0.0;
  // The truth, and the local model with the prior error.
  const detail::SurfaceMotion motion{amplitude, 2.0 * std::numbers::pi * o.beat_hz};
  haptics::IncisionForcePredictor truth_incision(detail::incisionParams(o, 1.0));
  haptics::ContactParams prior;
  prior.law = o.model_law;
  prior.stiffness = (1.0 + o.model_error) * o.tissue_stiffness;
  prior.damping = o.model_law == haptics::ContactLaw::kKelvinVoigt ? 2.0 : 0.4;  // c [N·s/m] or λ [s/m]
  const haptics::AdaptiveContactModel contact(prior, o.contact);
  detail::TeleopModel model =
      incision ? detail::TeleopModel(contact, detail::incisionParams(o, 1.0 + o.incision_model_error))
               : detail::TeleopModel(contact, motion);
  const double exp_scale = o.tissue_stiffness * 6e-3 / std::expm1(o.exponential_rate * 6e-3);
  haptics::DelayCompensator<detail::TeleopModel> compensator(model, o.compensator);
  haptics::PassivityOptions po = o.passivity;
  po.period = dt;
  haptics::PassivityController<1> passivity(po);
  haptics::RawFeedback<1> raw;
  haptics::LowPassFeedback<1> lowpass(o.lowpass_cutoff_hz, dt);
  haptics::WaveVariables<1> wave(o.wave_impedance);

  TeleopTrace tr;
  tr.round_trip = o.network.round_trip;
  const double k0 = incision ? detail::incisionParams(o, 1.0).contact_stiffness(2, 2) : o.tissue_stiffness;
  tr.force_scale = std::min(1.0, o.device.renderable_stiffness / k0);
  tr.linear_tissue = !incision && o.tissue_law == TissueLaw::kKelvinVoigt;
  bool torn = false;
  for (auto* v : {&tr.time, &tr.x_master, &tr.v_master, &tr.x_slave, &tr.f_display, &tr.f_tissue, &tr.surface,
                  &tr.stiffness})
    v->reserve(cycles);

  const Intent start = scenarioIntent(o.scenario, 0.0, depth, rate);
  double xm = start.x, vm = 0.0;        // master
  double xs = start.x, vs = 0.0;        // slave
  double x_cmd = start.x, v_cmd = 0.0;  // slave's command
  std::uint64_t slave_stamp = 0;        // newest command stamp the slave applied
  double wave_in_master = 0.0, wave_in_slave = 0.0;
  std::uint64_t wave_stamp_master = 0;
  const double omega = 2.0 * std::numbers::pi * o.slave.bandwidth_hz;
  const double wave_alpha = 1.0 - std::exp(-2.0 * std::numbers::pi * o.wave_filter_hz * dt);
  double wave_master_filtered = 0.0, wave_slave_filtered = 0.0;

  for (std::size_t k = 0; k < cycles; ++k) {
    const double t = static_cast<double>(k) * dt;
    const std::uint64_t stamp = k + 1;
    // Master: the measurements that have arrived.
    detail::BackwardPacket bp;
    while (backward.receive(t, bp)) {
      const F1 f(bp.force);
      // A baseline refuses an echo older than its newest (kStale): it keeps the newest, as intended.
      (void)raw.measurement(bp.echo, f);
      (void)lowpass.measurement(bp.echo, f);
      if (compensator.measurement(bp.echo, f) == core::Status::kOk &&
          compensator.model().adapt(bp.x, bp.v, bp.t, bp.force)) {
        compensator.resetCorrection();  // re-based: the remembered predictions are the old model's
      }
      if (bp.echo > wave_stamp_master) {
        wave_stamp_master = bp.echo;
        wave_in_master = bp.wave;
      }
    }
    // Master: the force to display (positive pushes the hand out of the tissue).
    double f_disp = 0.0, u_wave = 0.0;
    switch (o.method) {
      case FeedbackMethod::kCompensated: {
        F1 f = F1::Zero();
        if (compensator.command(stamp, detail::TeleopCommand{xm, vm, t}, f) == core::Status::kOk)
          f_disp = f(0);
        break;
      }
      case FeedbackMethod::kRaw:
      case FeedbackMethod::kPassivityOnly:
        f_disp = raw.output()(0);
        break;
      case FeedbackMethod::kLowPass:
        f_disp = lowpass.step()(0);
        break;
      case FeedbackMethod::kWaveVariables: {
        F1 force = F1::Zero(), u = F1::Zero();
        wave_master_filtered += wave_alpha * (wave_in_master - wave_master_filtered);
        if (wave.master(F1(vm), F1(wave_master_filtered), force, u) != core::Status::kOk) force = u = F1::Zero();
        f_disp = force(0);
        u_wave = u(0);
        break;
      }
    }
    f_disp *= tr.force_scale;
    if (o.method == FeedbackMethod::kCompensated || o.method == FeedbackMethod::kPassivityOnly) {
      F1 out = F1::Zero();
      // The passivity convention: force on the hand and the hand's velocity.
      if (passivity.filter(F1(-f_disp), F1(vm), out) != core::Status::kNonFiniteInput) f_disp = -out(0);
    }
    f_disp = std::clamp(f_disp, -o.device.saturation, o.device.saturation);
    // Master: the hand and the device (semi-implicit Euler).
    const Intent in = scenarioIntent(o.scenario, t, depth, rate);
    const double am =
        (o.arm.stiffness * (in.x - xm) + o.arm.damping * (in.v - vm) - o.device.damping * vm - f_disp) /
        o.arm.mass;
    tr.time.push_back(t);
    tr.x_master.push_back(xm);
    tr.v_master.push_back(vm);
    tr.f_display.push_back(f_disp);
    // kCapacityExceeded drops the packet and counts it in the channel's stats (the finite t cannot fail).
    (void)forward.send(detail::ForwardPacket{stamp, xm, vm, u_wave}, t);
    vm += am * dt;
    xm += vm * dt;

    // Slave: the newest command that has arrived.
    detail::ForwardPacket fp;
    while (forward.receive(t, fp)) {
      if (fp.stamp <= slave_stamp) continue;  // older, reordered or duplicated
      slave_stamp = fp.stamp;
      if (o.method != FeedbackMethod::kWaveVariables) {
        x_cmd = fp.x;
        v_cmd = fp.v;
      } else {
        wave_in_slave = fp.wave;
      }
    }
    // Tissue force on the slave.
    const double surface = o.surface_offset + motion.at(t);
    double k_true = o.tissue_stiffness;
    if (o.scenario == TeleopScenario::kStiffnessStep && t >= 0.5 * scenarioDuration(o.scenario))
      k_true *= o.step_factor;
    if (torn) k_true *= o.tear_factor;
    double f_tissue = 0.0;
    if (incision) {
      haptics::BladeState b;
      b.position = Eigen::Vector3d(0.0, 0.0, -xs);
      b.velocity = Eigen::Vector3d(0.0, 0.0, -vs);
      Eigen::Vector3d f;
      if (truth_incision.predict(b, f) == core::Status::kOk) f_tissue = f.z();
    } else {
      const double d = xs - surface, d_dot = vs - motion.rate(t);
      if (d > 0.0) {
        switch (o.tissue_law) {
          case TissueLaw::kKelvinVoigt:
            f_tissue = k_true * d + o.tissue_damping * d_dot;
            break;
          case TissueLaw::kExponential:
            f_tissue = (k_true / o.tissue_stiffness) * exp_scale * std::expm1(o.exponential_rate * d) + o.tissue_damping * d_dot;
            break;
          case TissueLaw::kHuntCrossley:
            f_tissue = k_true * 6e-3 * std::pow(d / 6e-3, o.hunt_crossley_exponent) * (1.0 + o.hunt_crossley_damping * d_dot);
            break;
        }
        f_tissue = std::max(0.0, f_tissue);
      }
      // The tear: in the second press (after the first press's period), once the force reaches
      // tear_force; it acts from the next cycle on.
      if (o.scenario == TeleopScenario::kTear && !torn && t >= 2.0 / rate && f_tissue >= o.tear_force) {
        torn = true;
        tr.event_time = t;
      }
    }
    const double f_meas = f_tissue + (o.slave.sensor_noise > 0.0 ? noise(rng) : 0.0);
    double wave_back = 0.0;
    if (o.method == FeedbackMethod::kWaveVariables) {
      F1 xdot = F1::Zero(), v = F1::Zero();
      wave_slave_filtered += wave_alpha * (wave_in_slave - wave_slave_filtered);
      if (wave.slave(F1(wave_slave_filtered), F1(f_meas), xdot, v) != core::Status::kOk) xdot = v = F1::Zero();
      v_cmd = xdot(0);
      x_cmd += v_cmd * dt;
      wave_back = v(0);
    }
    (void)backward.send(detail::BackwardPacket{slave_stamp, f_meas, xs, vs, t, wave_back}, t);  // as forward
    tr.x_slave.push_back(xs);
    tr.f_tissue.push_back(f_tissue);
    tr.surface.push_back(surface);
    tr.stiffness.push_back(incision ? 0.0 : k_true);  // 0: an incision (no one stiffness)
    // Slave dynamics: critically damped position control with velocity feed-forward.
    const double as = omega * omega * (x_cmd - xs) + 2.0 * omega * (v_cmd - vs);
    vs += as * dt;
    xs += vs * dt;
  }
  tr.model_changes = compensator.model().contact().changes();
  tr.model_relocations = compensator.model().contact().relocations();
  return tr;
}

/// Compares a run with the same run without delay (same scenario, seed and tissue; raw feedback
/// over a perfect link is the usual reference).
/// @param run the delayed run
/// @param reference the undelayed run (same length)
/// @throws InvalidInput for traces of different lengths or shorter than 2 s
inline TeleopMetrics compareTeleoperation(const TeleopTrace& run, const TeleopTrace& reference) {
  const std::size_t n = run.time.size();
  if (n != reference.time.size()) throw InvalidInput("reference", "must have as many cycles as the run");
  if (n < 2000) throw InvalidInput("run", "is shorter than 2 s");
  const double dt = run.time[1] - run.time[0];
  TeleopMetrics m;
  const auto hf = [&](const std::vector<double>& f) {  // RMS of f minus its centred 50 ms moving average
    const std::size_t h = static_cast<std::size_t>(std::llround(0.025 / dt));
    std::vector<double> prefix(n + 1, 0.0);
    for (std::size_t i = 0; i < n; ++i) prefix[i + 1] = prefix[i] + f[i];
    double s = 0.0;
    for (std::size_t i = h; i + h < n; ++i) {
      const double mean = (prefix[i + h + 1] - prefix[i - h]) / static_cast<double>(2 * h + 1);
      s += (f[i] - mean) * (f[i] - mean);
    }
    return std::sqrt(s / static_cast<double>(n - 2 * h));
  };
  double se = 0.0, peak = 0.0, peak_ref = 0.0, energy = 0.0, loading = 0.0;
  // Perceived stiffness: least squares f = K·δ + b over the samples indenting more than 0.5 mm, with
  // δ the master's indentation; when the stiffness changes (a step, a tear), over the samples with
  // the final stiffness only. Ratio to the true k as rendered for a Kelvin–Voigt tissue, to the
  // undelayed run's slope for the others.
  const bool changes = run.stiffness.front() != run.stiffness.back();
  const auto slope = [&](const TeleopTrace& tr) {
    double sdd = 0, sd = 0, sf = 0, sdf = 0, cnt = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double d = tr.x_master[i] - tr.surface[i];
      if (d > 5e-4 && (!changes || tr.stiffness[i] == tr.stiffness.back()) && tr.stiffness[i] > 0.0) {
        sdd += d * d;
        sd += d;
        sf += tr.f_display[i];
        sdf += d * tr.f_display[i];
        cnt += 1;
      }
    }
    const double det = cnt * sdd - sd * sd;
    return (cnt > 10 && det > 0.0) ? (cnt * sdf - sd * sf) / det : 0.0;
  };
  for (std::size_t i = 0; i < n; ++i) {
    const double e = run.f_display[i] - reference.f_display[i];
    se += e * e;
    peak = std::max(peak, run.f_tissue[i]);
    peak_ref = std::max(peak_ref, reference.f_tissue[i]);
    energy += -run.f_display[i] * run.v_master[i] * dt;
    loading += std::max(0.0, reference.f_display[i] * reference.v_master[i]) * dt;
    if (run.x_master[i] < run.surface[i] - 5e-4) m.free_air_force = std::max(m.free_air_force, std::abs(run.f_display[i]));
  }
  m.force_rmse = std::sqrt(se / static_cast<double>(n));
  if (run.stiffness.back() == 0.0) {
    m.stiffness_ratio = std::numeric_limits<double>::quiet_NaN();  // an incision has no one stiffness
  } else if (run.linear_tissue) {
    m.stiffness_ratio = slope(run) / (run.force_scale * run.stiffness.back());
  } else {
    const double ref = slope(reference);
    m.stiffness_ratio = ref > 0.0 ? slope(run) / ref : 0.0;
  }
  m.energy_ratio = loading > 0.0 ? energy / loading : 0.0;
  if (std::isfinite(run.event_time)) {
    const auto first = static_cast<std::size_t>(std::llround(run.event_time / dt));
    const auto hold = static_cast<std::size_t>(std::llround(0.05 / dt));
    std::size_t within = 0, i = first;
    for (; i < n; ++i) {
      const bool close = std::abs(run.f_display[i] - reference.f_display[i]) <= 0.2 * std::abs(reference.f_display[i]) + 0.05;
      within = close ? within + 1 : 0;
      if (within >= hold) break;
    }
    m.tear_time = static_cast<double>((i < n ? i + 1 - hold : n) - first) * dt;
  }
  m.peak_ratio = peak_ref > 0.0 ? peak / peak_ref : 0.0;
  const auto lag = static_cast<std::size_t>(std::llround(0.5 * run.round_trip / dt));
  double pe = 0.0;
  for (std::size_t i = lag; i < n; ++i)
    pe += (run.x_slave[i] - run.x_master[i - lag]) * (run.x_slave[i] - run.x_master[i - lag]);
  m.position_error = std::sqrt(pe / static_cast<double>(n - lag));
  const auto rest = static_cast<std::size_t>(std::llround(0.5 / dt));
  double drift = 0.0;
  for (std::size_t i = n - rest; i < n; ++i) drift += std::abs(run.x_slave[i] - run.x_master[i]);
  m.drift = drift / static_cast<double>(rest);
  m.hf_rms = hf(run.f_display);
  const double hf_ref = hf(reference.f_display);
  m.hf_ratio = hf_ref > 0.0 ? m.hf_rms / hf_ref : 0.0;
  m.channel_energy = energy;
  return m;
}

}  // namespace fulcrum::sim
