/// @file
/// `SwitchingServo`: position-based servoing (PBVS) towards a triangulated target, then image-based
/// servoing (IBVS) once the tool is seen in both images close to the target ([Paper] §3.2), with a
/// continuity term so the command does not jump at a switch, tip-speed saturation, and a state that
/// says which law is active and why.
#pragma once

#include <cmath>
#include <cstdint>

#include <Eigen/Core>

#include "fulcrum/core/finite.hpp"
#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/status.hpp"
#include "fulcrum/core/twist.hpp"
#include "fulcrum/vision/camera.hpp"
#include "fulcrum/vision/control_law.hpp"
#include "fulcrum/vision/online_calibration.hpp"
#include "fulcrum/vision/stereo.hpp"

namespace fulcrum::vision {

/// Where the IBVS law takes the tool tip's 3-D position (the depth of the interaction matrix).
enum class DepthSource : std::uint8_t {
  kKinematic,     ///< from the kinematic chain (`ServoMeasurement::tool_in_camera`), as the paper does
  kTriangulated,  ///< triangulated from the tool's two image points (falls back to kinematic if that fails)
};

/// Options of the switching servo.
template <class Scalar>
struct SwitchingOptions {
  Scalar pbvs_gain = Scalar(2.0);          ///< λ of PBVS [1/s]
  Scalar ibvs_gain = Scalar(2.0);          ///< λ of IBVS [1/s]
  Scalar switch_distance = Scalar(0.015);  ///< enter IBVS when the estimated tool–target distance is below [m]
  Scalar blend_time = Scalar(0.3);         ///< time constant τ of the continuity term [s] (> 0)
  Scalar max_speed = Scalar(0.02);         ///< tip-speed saturation [m/s] (> 0)
  bool allow_ibvs = true;  ///< false: PBVS only (the baseline the paper compares against)
  int lost_frames = 30;  ///< frames to hold still after the tool is lost in IBVS before falling back to PBVS
  DepthSource depth = DepthSource::kKinematic;  ///< depth of the IBVS law
  /// Refine the stereo model's extrinsic rotation on line from the tool's image points and its depth
  /// from the chain (`StereoRotationRefiner`), and triangulate the target with the refined rig. Until
  /// the tool has been seen in both images, the stereo model is unchecked and PBVS aims at the target's left ray
  /// at the chain tool's depth (the move that brings the tool into view) instead of trusting its depth.
  bool refine_extrinsics = true;
  StereoRefinerOptions<Scalar> refiner{};  ///< the refiner's prior and thresholds
  /// Re-estimate the hand–eye registration from the pairs (chain tip, triangulated tip) whenever the
  /// tool is seen at a new place (`RegistrationEstimator`, Eigen's umeyama; compact pairs correct the
  /// translation, spread ones the rotation too): when the tool leaves the image or IBVS cannot start,
  /// the correction in use is the one from everything seen so far. The servo works in the corrected
  /// frame: the chain's tip mapped by the correction, the command mapped back into the chain's frame.
  bool recover_registration = true;
  RegistrationOptions<Scalar> registration{};  ///< the estimator's thresholds and prior
};

/// Which law is active.
enum class ServoMode : std::uint8_t {
  kIdle,  ///< no valid command this cycle (bad input, no target yet): zero velocity
  kPbvs,  ///< position-based, towards the triangulated target
  kIbvs,  ///< image-based, on the tool's and target's image points
  kHold,  ///< the tool was lost during IBVS: zero velocity for up to `lost_frames` frames
};

/// Why the servo is in its mode.
enum class ServoReason : std::uint8_t {
  kNone,           ///< before the first step
  kBadInput,       ///< NaN or infinite time or kinematic estimate
  kNoTarget,       ///< the target has never been triangulated
  kToolNotSeen,    ///< PBVS: the tool is not detected in both images
  kFar,            ///< PBVS: seen, but farther than `switch_distance`
  kSeenAndNear,    ///< IBVS: seen in both images and near (IBVS stays on while the tool stays seen)
  kToolLost,       ///< hold, then PBVS: the tool disappeared from an image during IBVS
  kLawFailed,      ///< PBVS: the image law had no solution (point behind a camera, singular)
};

/// One frame's measurements. Pixels are raw (distorted) image coordinates.
template <class Scalar>
struct ServoMeasurement {
  Vector3<Scalar> tool_in_camera = Vector3<Scalar>::Zero();  ///< tool tip from the kinematic chain, left-camera frame [m]
  /// The tool tip was found in the images. A pixel outside its image (or NaN) counts as not found in
  /// that image: seen in both, the tip serves every law; seen in one, it still corrects the
  /// registration (its ray, at the chain's depth).
  bool tool_detected = false;
  Vector2<Scalar> tool_left = Vector2<Scalar>::Zero();     ///< tool tip, left image [px]
  Vector2<Scalar> tool_right = Vector2<Scalar>::Zero();    ///< tool tip, right image [px]
  bool target_detected = false;  ///< the target (laser dot) was found in both images
  Vector2<Scalar> target_left = Vector2<Scalar>::Zero();   ///< target, left image [px]
  Vector2<Scalar> target_right = Vector2<Scalar>::Zero();  ///< target, right image [px]
};

/// What the servo did in its last step.
template <class Scalar>
struct ServoState {
  ServoMode mode = ServoMode::kIdle;         ///< active law
  ServoReason reason = ServoReason::kNone;   ///< why
  Scalar distance = 0;     ///< estimated tool–target distance (kinematic tool, triangulated target) [m]
  Scalar image_error = 0;  ///< ‖tool − target‖ over the four normalised coordinates (IBVS only, else 0)
  Vector3<Scalar> target = Vector3<Scalar>::Zero();  ///< the latest triangulated target, left-camera frame [m]
  int registration_updates = 0;  ///< registration re-estimations so far
  /// The registration correction in use: the left-camera frame the stereo model sees from the one the
  /// chain believes (P_camera = T·P_chain); identity until the tool has been seen.
  core::Isometry3<Scalar> T_camera_chain = core::Isometry3<Scalar>::Identity();
};

/// The switching controller. Its output is the desired linear velocity of the tool tip in the
/// left-camera frame as the chain believes it (the frame of `ServoMeasurement::tool_in_camera`):
/// eye-to-hand, the camera rides on another arm, so `EyeToHandChain` takes it to the instrument's
/// robot and through the trocar to joint rates.
///
/// - PBVS: v = −λ_p·(p_tool − p_target), the tool from the kinematic chain and the target triangulated
///   (midpoint) from its two image points; its accuracy is that of the registration and the chain.
/// - IBVS: the one-point stereo law v = −λ_i·J⁺·e (`stereoPointMotion`, exactly rank 3) on
///   e = s_tool − s_target; when the tool and the target coincide in both images they coincide in
///   space, whatever the calibration error.
/// - Switching: IBVS starts when the tool is seen in both images within `switch_distance` and stays on
///   while it is seen; a lost tool holds still for `lost_frames` frames, then PBVS resumes.
/// - Continuity: at a switch at time t_s the difference Δ between what the previous law commands at
///   t_s and what the new law commands is added back with weight exp(−(t − t_s)/τ): the command at
///   the switch is the previous law's (no jump), and the difference fades with τ.
/// - Saturation: ‖v‖ ≤ `max_speed`.
/// - A wrong stereo calibration: every frame the tool is seen refines the model's extrinsic rotation
///   from the tool's depth in the chain (`refine_extrinsics`), and the target is triangulated again
///   with the refined rig, so a few degrees of rotation error do not turn the target's depth into
///   nonsense (or put it behind the cameras). Until the tool has been seen in both images, PBVS aims
///   at the target's ray at the tool's depth.
/// - A wrong registration: every frame the tool is seen at a new place adds a pair (chain tip,
///   triangulated tip; or, seen by one camera only, the point of its ray at the chain's depth), and
///   the registration is re-estimated from the pairs so far (`recover_registration`); the servo works
///   in the corrected frame (the chain's tip mapped into the camera frame by the correction, the
///   command mapped back into the chain's frame), so when the tool leaves the image or IBVS cannot
///   start, PBVS goes on with what the tool showed.
///
/// `step` is `noexcept` and allocation-free; on bad input it returns a status and a zero command.
template <class Scalar>
class SwitchingServo {
 public:
  /// @param rig the calibrated stereo endoscope (as believed: the servo's model, not the truth)
  /// @param options gains, switch distance, blend time, speed limit, on-line corrections
  /// @throws InvalidInput naming the option for a non-positive gain, blend time, distance or speed,
  ///         or an invalid refiner or registration option
  SwitchingServo(const StereoRig<Scalar>& rig, const SwitchingOptions<Scalar>& options)
      : model_(rig), rig_(rig), options_(options), refiner_(rig.T_R_L, options.refiner), registration_(options.registration) {
    auto positive = [](Scalar x) { return std::isfinite(x) && x > Scalar(0); };
    if (!positive(options.pbvs_gain)) throw InvalidInput("SwitchingOptions.pbvs_gain", "must be finite and > 0");
    if (!positive(options.ibvs_gain)) throw InvalidInput("SwitchingOptions.ibvs_gain", "must be finite and > 0");
    if (!positive(options.switch_distance)) throw InvalidInput("SwitchingOptions.switch_distance", "must be finite and > 0");
    if (!positive(options.blend_time)) throw InvalidInput("SwitchingOptions.blend_time", "must be finite and > 0");
    if (!positive(options.max_speed)) throw InvalidInput("SwitchingOptions.max_speed", "must be finite and > 0");
    if (options.lost_frames < 0) throw InvalidInput("SwitchingOptions.lost_frames", "must be >= 0");
  }

  /// One servo cycle.
  /// @param t time [s], non-decreasing from call to call
  /// @param m this frame's measurements
  /// @param[out] v_left desired tip velocity in the chain's left-camera frame [m/s]; zero unless `kOk`
  /// @return `kOk` (PBVS or IBVS); `kNonFiniteInput` (NaN time or kinematic estimate); `kNotReady`
  ///         (no target triangulated yet); `kStale` (holding after the tool was lost). On every
  ///         non-`kOk` status the command is zero and the mode is kIdle or kHold.
  [[nodiscard]] Status step(Scalar t, const ServoMeasurement<Scalar>& m, Vector3<Scalar>& v_left) noexcept {
    v_left.setZero();
    state_.image_error = Scalar(0);
    if (!core::allFinite(t) || !core::allFinite(m.tool_in_camera)) return idle(ServoReason::kBadInput, Status::kNonFiniteInput);
    // The tool's image points first: they refine the stereo model the target is triangulated with.
    Vector2<Scalar> xl, xr;  // tool, normalised
    const bool seen_left = m.tool_detected && normalizeOne(rig_.left, m.tool_left, xl);
    const bool seen_right = m.tool_detected && normalizeOne(rig_.right, m.tool_right, xr);
    const bool seen = seen_left && seen_right;
    stereo_seen_ = stereo_seen_ || seen;
    // The chain's own depth, not the registration-corrected one: the correction is fitted to the
    // refined stereo, and feeding it back would let the two settle on the refiner's prior.
    if (seen && options_.refine_extrinsics && refiner_.add(m.tool_in_camera, xl, xr) == Status::kOk) {
      rig_.T_R_L = refiner_.refined();
    }
    // The tool triangulated once per frame (with the rig as refined): the registration's pair and
    // the IBVS law's triangulated depth.
    Vector3<Scalar> tool_tri = Vector3<Scalar>::Zero();
    const bool triangulated = seen && rig_.triangulateMidpoint(xl, xr, tool_tri) == Status::kOk;
    if ((seen_left || seen_right) && options_.recover_registration) {
      Vector3<Scalar> p = tool_tri;
      core::Isometry3<Scalar> T;
      if ((seen ? triangulated : rayAtDepth(seen_left, xl, xr, m.tool_in_camera.z(), p)) &&
          registration_.add(m.tool_in_camera, p) == Status::kOk &&
          registration_.estimate(T) == Status::kOk) {  // kStale: not moved; kNotReady: too few pairs
        state_.T_camera_chain = T;
        ++state_.registration_updates;
      }
    }
    const Vector3<Scalar> tool = state_.T_camera_chain * m.tool_in_camera;  // the chain's tip, corrected
    Vector2<Scalar> tl, tr;  // target, normalised
    if (m.target_detected && normalizePair(m.target_left, m.target_right, tl, tr)) {
      target_features_ << tl, tr;
      have_target_features_ = true;
    }
    if (have_target_features_) {  // again every frame: the rig may have been refined
      Vector3<Scalar> p;
      const auto tl_now = target_features_.template head<2>();
      if (options_.refine_extrinsics && !stereo_seen_ && tool.z() > Scalar(0)) {
        // The stereo model not yet checked against the tool: the target's ray at the tool's depth.
        state_.target = tool.z() * Vector3<Scalar>(tl_now.x(), tl_now.y(), Scalar(1));
        have_target_ = true;
      } else if (rig_.triangulateMidpoint(tl_now, target_features_.template tail<2>(), p) == Status::kOk) {
        state_.target = p;
        have_target_ = true;
      }
    }
    if (!have_target_) return idle(ServoReason::kNoTarget, Status::kNotReady);
    state_.distance = (tool - state_.target).norm();

    const bool was_ibvs = state_.mode == ServoMode::kIbvs || state_.mode == ServoMode::kHold;
    Vector3<Scalar> v = Vector3<Scalar>::Zero();
    ServoMode next = ServoMode::kPbvs;
    ServoReason why = seen ? ServoReason::kFar : ServoReason::kToolNotSeen;
    if (seen && options_.allow_ibvs && (was_ibvs || state_.distance < options_.switch_distance)) {
      Eigen::Matrix<Scalar, 4, 1> e;
      e << xl, xr;
      e -= target_features_;
      Vector3<Scalar> P = tool;
      if (options_.depth == DepthSource::kTriangulated && triangulated) P = tool_tri;
      if (stereoPointMotion(P, e, rig_.T_R_L, options_.ibvs_gain, v) == Status::kOk) {
        next = ServoMode::kIbvs;
        why = ServoReason::kSeenAndNear;
        state_.image_error = e.norm();
        lost_count_ = 0;
      } else {
        why = ServoReason::kLawFailed;
      }
    }
    if (!seen && was_ibvs) {
      why = ServoReason::kToolLost;
      if (lost_count_ < options_.lost_frames) {
        ++lost_count_;
        return hold(t);
      }
    }
    const Vector3<Scalar> v_pbvs = -options_.pbvs_gain * (tool - state_.target);
    if (next == ServoMode::kPbvs) v = v_pbvs;
    if (next != state_.mode) {
      // The continuity term: at the switch the command is what the previous law (with its own
      // decaying term) commands now, so it does not jump; the difference then fades with τ.
      Vector3<Scalar> previous = Vector3<Scalar>::Zero();  // after kIdle / kHold the command was zero
      if (state_.mode == ServoMode::kPbvs) previous = v_pbvs;
      if (state_.mode == ServoMode::kIbvs) previous = last_law_;  // the IBVS law of the last frame
      previous += std::exp(-(t - switch_time_) / options_.blend_time) * offset_;
      offset_ = previous - v;
      switch_time_ = t;
    }
    last_law_ = v;
    v += std::exp(-(t - switch_time_) / options_.blend_time) * offset_;
    const Scalar speed = v.norm();
    if (speed > options_.max_speed) v *= options_.max_speed / speed;
    state_.mode = next;
    state_.reason = why;
    v_left = state_.T_camera_chain.linear().transpose() * v;  // into the chain's frame
    return Status::kOk;
  }

  /// What the last step did.
  [[nodiscard]] const ServoState<Scalar>& state() const noexcept { return state_; }

  /// Forget the target, the mode, the continuity term and the on-line corrections (a new servo task).
  void reset() noexcept {
    state_ = ServoState<Scalar>{};
    have_target_ = false;
    have_target_features_ = false;
    stereo_seen_ = false;
    lost_count_ = 0;
    offset_.setZero();
    refiner_.reset();
    registration_.reset();
    rig_ = model_;
  }

  /// The servo's stereo model as it stands (the given rig with the refined extrinsic rotation).
  [[nodiscard]] const StereoRig<Scalar>& rig() const noexcept { return rig_; }
  /// The stereo model as given at construction.
  [[nodiscard]] const StereoRig<Scalar>& modelRig() const noexcept { return model_; }

 private:
  static bool normalizeOne(const PinholeCamera<Scalar>& camera, const Vector2<Scalar>& pixel, Vector2<Scalar>& x) noexcept {
    return core::allFinite(pixel) && camera.inImage(pixel) && camera.normalize(pixel, x) == Status::kOk;
  }

  // The tool seen by one camera only (the left when `left`): the point of its ray at the chain's depth
  // z, left-camera frame (lateral information only).
  bool rayAtDepth(bool left, const Vector2<Scalar>& xl, const Vector2<Scalar>& xr, Scalar z,
                  Vector3<Scalar>& p) const noexcept {
    if (!(z > Scalar(0))) return false;
    if (left) {
      p = z * Vector3<Scalar>(xl.x(), xl.y(), Scalar(1));
      return true;
    }
    const core::Isometry3<Scalar> T_L_R = rig_.T_R_L.inverse();
    const Vector3<Scalar> o = T_L_R.translation(), d = T_L_R.linear() * Vector3<Scalar>(xr.x(), xr.y(), Scalar(1));
    if (!(d.z() > Scalar(0))) return false;
    p = o + ((z - o.z()) / d.z()) * d;
    return true;
  }

  bool normalizePair(const Vector2<Scalar>& pl, const Vector2<Scalar>& pr, Vector2<Scalar>& xl,
                     Vector2<Scalar>& xr) const noexcept {
    return normalizeOne(rig_.left, pl, xl) && normalizeOne(rig_.right, pr, xr);
  }

  // A zero command that restarts the continuity term from rest.
  [[nodiscard]] Status idle(ServoReason why, Status s) noexcept {
    state_.mode = ServoMode::kIdle;
    state_.reason = why;
    offset_.setZero();
    return s;
  }

  [[nodiscard]] Status hold(Scalar t) noexcept {
    state_.mode = ServoMode::kHold;
    state_.reason = ServoReason::kToolLost;
    offset_.setZero();
    switch_time_ = t;
    return Status::kStale;
  }

  StereoRig<Scalar> model_;
  StereoRig<Scalar> rig_;
  SwitchingOptions<Scalar> options_;
  StereoRotationRefiner<Scalar> refiner_;
  RegistrationEstimator<Scalar> registration_;
  ServoState<Scalar> state_;
  Eigen::Matrix<Scalar, 4, 1> target_features_ = Eigen::Matrix<Scalar, 4, 1>::Zero();
  bool have_target_ = false;
  bool have_target_features_ = false;
  bool stereo_seen_ = false;  // the tool has been seen in both images (the stereo model checked)
  int lost_count_ = 0;
  Vector3<Scalar> last_law_ = Vector3<Scalar>::Zero();
  Vector3<Scalar> offset_ = Vector3<Scalar>::Zero();
  Scalar switch_time_ = Scalar(0);
};

using SwitchingServod = SwitchingServo<double>;  ///< `double` switching servo.

}  // namespace fulcrum::vision
