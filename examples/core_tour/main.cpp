// fulcrum-core-tour: the core module in a simulated 1 kHz loop.
//
// An instrument tip turns from one orientation to another with slerp over one second; its velocity,
// measured in the tip frame, is re-expressed in the camera frame with the twist transform; a
// 150-cycle delay line (ring buffer) plays the role of a network; a NaN sensor sample is refused with
// a status instead of propagating. Prints a short report; exits non-zero if a check fails.
#include <cmath>
#include <cstdio>

#include <fulcrum/core.hpp>

int main() {
  using namespace fulcrum::core;  // NOLINT(google-build-using-namespace): example
  constexpr double kDt = 1e-3;      // 1 kHz
  constexpr int kCycles = 1000;     // one second
  constexpr std::size_t kDelay = 150;

  Quaterniond q_start = Quaterniond::Identity();
  Quaterniond q_goal;
  if (fromAxisAngle(Eigen::Vector3d(0.2, 1.0, 0.1), 1.2, q_goal) != Status::kOk) return 1;

  Isometry3d T_cam_tip = Isometry3d::Identity();  // camera looking at the tip from 8 cm
  T_cam_tip.translation() << 0.01, -0.02, 0.08;

  RingBuffer<Stamped<Eigen::Vector3d>, kDelay> delay_line;
  Quaterniond q_prev = q_start;
  double max_speed_cam = 0.0;
  double delayed_latency = 0.0;
  int refused = 0;
  for (int k = 0; k <= kCycles; ++k) {
    const double t = k * kDt;
    Quaterniond q;
    if (slerp(q_start, q_goal, t, q) != Status::kOk) return 1;
    // Angular velocity of the tip from two consecutive orientations, in the tip frame.
    Eigen::Vector3d omega_tip;
    if (logQuaternion(Quaterniond(q_prev.conjugate() * q).normalized(), omega_tip) != Status::kOk) return 1;
    omega_tip /= kDt;
    q_prev = q;
    Twistd xi_tip;
    xi_tip << 0.0, 0.0, 0.005, omega_tip;  // 5 mm/s insertion along the shaft
    Twistd xi_cam;
    if (transformTwist(T_cam_tip, xi_tip, xi_cam) != Status::kOk) return 1;
    max_speed_cam = std::max(max_speed_cam, xi_cam.head<3>().norm());

    // The force sensor sends a sample per cycle through the delay line; one sample is corrupt.
    Eigen::Vector3d f(0.0, 0.0, 0.5 * t);
    if (k == 500) f.x() = std::nan("");
    Stamped<Eigen::Vector3d> sample{t, f};
    if (!allFinite(sample)) {
      ++refused;  // a real loop would hold the last safe value
      continue;
    }
    if (delay_line.full()) {
      Stamped<Eigen::Vector3d> arrived;
      if (delay_line.popFront(arrived) != Status::kOk) return 1;
      delayed_latency = t - arrived.t;
    }
    (void)delay_line.tryPush(sample);  // kCapacityExceeded cannot happen: a full line was popped above
  }
  double total_angle = 0.0;
  if (angularDistance(q_start, q_goal, total_angle) != Status::kOk) return 1;
  Quaterniond q_end;
  if (slerp(q_start, q_goal, 1.0, q_end) != Status::kOk) return 1;
  double end_error = 0.0;
  if (angularDistance(q_end, q_goal, end_error) != Status::kOk) return 1;

  std::printf("fulcrum %s core tour (1 kHz, %d cycles)\n", fulcrum::versionString(), kCycles);
  std::printf("  slerp: turned %.6f rad, end orientation error %.3e rad\n", total_angle, end_error);
  std::printf("  twist transform: peak tip speed seen from the camera %.2f mm/s\n", 1e3 * max_speed_cam);
  std::printf("  delay line: %zu cycles -> latency %.1f ms\n", kDelay, 1e3 * delayed_latency);
  std::printf("  NaN sensor samples refused: %d (status: %s)\n", refused, toString(Status::kNonFiniteInput));
  const bool ok = end_error < 1e-12 && std::abs(delayed_latency - kDelay * kDt) < 2e-3 + 1e-9 && refused == 1;
  std::printf("%s\n", ok ? "all checks passed" : "CHECK FAILED");
  return ok ? 0 : 1;
}
