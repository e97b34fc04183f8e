// fulcrum-trajectory-tour: the paper's four tasklet motions (eq. 3–6), sampled at 1 kHz.
//
// A linear motion (line + slerp), a planar spline through waypoints on an inclined plane, a
// force-restricted approach that meets a simulated tissue surface (a spring, 400 N/m) and stops when
// the contact force exceeds 0.6 N, and a synchronized follower of the spline (a similarity map).
// Prints a line per primitive and writes trajectory.csv into the output folder
// (plot: /usr/bin/python3 scripts/plot_trajectory.py DIR).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <fulcrum/trajectory.hpp>

#include "expect_ok.hpp"

namespace {

using namespace fulcrum::trajectory;  // NOLINT(google-build-using-namespace): example
using fulcrum::Status;

Isometry3<double> pose(const Eigen::Vector3d& p, double angle, const Eigen::Vector3d& axis) {
  Isometry3<double> T = Isometry3<double>::Identity();
  T.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  T.translation() = p;
  return T;
}

void write(std::ofstream& csv, const char* name, double t, const MotionSample<double>& s, double force) {
  const Eigen::Vector3d p = s.pose.translation();
  csv << name << ',' << t << ',' << p.x() << ',' << p.y() << ',' << p.z() << ',' << s.twist.head<3>().norm() << ','
      << s.twist.tail<3>().norm() << ',' << s.s << ',' << force << '\n';
}

template <class P>
double play(std::ofstream& csv, const char* name, const P& primitive) {
  MotionSample<double> s;
  double vmax = 0;
  for (int k = 0;; ++k) {
    const double t = std::min(1e-3 * k, primitive.duration());
    if (primitive.sample(t, s) != Status::kOk) break;
    vmax = std::max(vmax, s.twist.template head<3>().norm());
    write(csv, name, t, s, 0.0);
    if (t >= primitive.duration()) break;
  }
  return vmax;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out = "out/trajectory";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) {
      out = argv[++i];
    } else {
      std::printf("usage: fulcrum-trajectory-tour [--out DIR]\n");
      return a == "--help" ? 0 : 2;
    }
  }
  std::filesystem::create_directories(out);
  std::ofstream csv(out + "/trajectory.csv");
  csv << "primitive,t,x,y,z,speed,angular_speed,s,force\n";
  CartesianLimits<double> limits;  // 5 cm/s, 0.2 m/s², 2 m/s³; 1 rad/s, 4 rad/s², 40 rad/s³

  const LinearMotion<double> line(pose({0, 0, 0}, 0, {0, 0, 1}), pose({0.06, 0.02, -0.01}, 1.0, {1, 1, 0}), limits);
  const double v_line = play(csv, "linear", line);
  std::printf("linear          %.3f s, %.1f mm, %.2f rad, peak %.1f mm/s\n", line.duration(), 1e3 * line.length(),
              line.angle(), 1e3 * v_line);

  const Matrix3<double> tilt = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX()).toRotationMatrix();
  std::vector<Vector3<double>> waypoints;
  for (int i = 0; i < 9; ++i) {
    const double a = 0.35 * i;
    waypoints.push_back(tilt * Eigen::Vector3d(0.03 * std::sin(a), 0.012 * i, 0) + Eigen::Vector3d(0.0, 0.05, 0));
  }
  const PlanarSplineMotion<double> spline(waypoints, Quaternion<double>::Identity(),
                                          Quaternion<double>(Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitZ())), limits);
  const double v_spline = play(csv, "spline", spline);
  std::printf("planar spline   %.3f s, %.1f mm arc through %zu waypoints, peak %.1f mm/s\n", spline.duration(),
              1e3 * spline.length(), waypoints.size(), 1e3 * v_spline);

  const SynchronizedMotion<PlanarSplineMotion<double>> follower(
      spline, AffineMap<double>::similarity(0.7, Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix(),
                                            Eigen::Vector3d(0.06, 0.0, 0.01)));
  const double v_follow = play(csv, "synchronized", follower);
  std::printf("synchronized    %.3f s (the spline's), scale 0.7, peak %.1f mm/s\n", follower.duration(), 1e3 * v_follow);

  // Force-restricted approach along −z onto a surface at z = −0.03 m (spring 400 N/m), threshold 0.6 N.
  ForceWatch<double> watch;
  watch.threshold = 0.6;
  watch.braking_deceleration = 0.4;
  ForceRestrictedMotion<double> approach(pose({0.1, 0.0, 0.0}, 0, {0, 0, 1}), pose({0.1, 0.0, -0.05}, 0.8, {0, 0, 1}),
                                         limits, watch);
  MotionSample<double> s;
  double force = 0;
  for (int k = 0; k < 2500; ++k) {
    const double t = 1e-3 * k;
    const fulcrum::core::Status st = approach.step(t, fulcrum::core::ForceSampled{t, Eigen::Vector3d(0, 0, force)}, s);
    // kThresholdReached: the force stopped the approach and the sample brakes, as meant.
    if (st != fulcrum::core::Status::kThresholdReached) fulcrum::examples::expectOk(st, "approach.step");
    const double depth = -0.03 - s.pose.translation().z();
    force = depth > 0 ? 400.0 * depth : 0.0;  // the sensor reads it next cycle
    write(csv, "force_restricted", t, s, force);
  }
  const auto& e = approach.event();
  std::printf("force-restricted stopped at t = %.3f s (force %.3f N, %.2f mN over), %.2f mm past the trigger, "
              "rotation finished in place; %s\n",
              e.t, e.measure, 1e3 * e.excess, 1e3 * (s.pose.translation() - e.position).norm(),
              e.triggered() ? "goal not reached" : "goal reached");
  std::printf("CSV written to %s/trajectory.csv (plot: /usr/bin/python3 scripts/plot_trajectory.py %s)\n", out.c_str(),
              out.c_str());
  return e.triggered() ? 0 : 1;
}
