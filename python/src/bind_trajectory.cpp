// fulcrum.trajectory: the four tasklet motions (linear, planar spline, force-restricted, needle arc),
// each sampled at one time or at an array of times into NumPy arrays.
#include <string>
#include <vector>

#include <pybind11/stl.h>

#include "common.hpp"
#include "fulcrum/trajectory.hpp"

namespace fulcrum::python {
namespace {

using namespace trajectory;  // NOLINT(google-build-using-namespace): binding TU
using Sample = MotionSample<double>;

py::dict sampleDict(const Sample& s) {
  py::dict d;
  d["pose"] = array(s.pose);
  d["twist"] = array(s.twist);
  d["acceleration"] = array(s.acceleration);
  d["s"] = s.s;
  return d;
}

/// sample(t) and sample_many(times) for a primitive.
template <class P, class Class>
void samplers(Class& c) {
  c.def("sample", [](const P& p, double t) {
    Sample s;
    check(p.sample(t, s), "sample");
    return sampleDict(s);
  }, py::arg("t"), "The sample at local time t in [0, duration]: {'pose' (4, 4), 'twist' (6,), 'acceleration' (6,), 's'}.");
  c.def("sample_many", [](const P& p, const py::handle& times) {
    const Array t = Array::ensure(times);
    if (!t || t.ndim() != 1) throw py::value_error("times: expected a 1-D array");
    const py::ssize_t n = t.shape(0);
    py::array_t<double> pose({n, py::ssize_t(4), py::ssize_t(4)}), twist({n, py::ssize_t(6)}),
        acc({n, py::ssize_t(6)}), s(n);
    for (py::ssize_t i = 0; i < n; ++i) {
      Sample m;
      check(p.sample(t.at(i), m), "sample_many");
      Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(pose.mutable_data(i)) = m.pose.matrix();
      for (int k = 0; k < 6; ++k) {
        twist.mutable_at(i, k) = m.twist(k);
        acc.mutable_at(i, k) = m.acceleration(k);
      }
      s.mutable_at(i) = m.s;
    }
    py::dict d;
    d["pose"] = pose;
    d["twist"] = twist;
    d["acceleration"] = acc;
    d["s"] = s;
    return d;
  }, py::arg("times"), "Samples at an array of times (n,): {'pose' (n, 4, 4), 'twist' (n, 6), 'acceleration' (n, 6), 's' (n,)}.");
  c.def_property_readonly("duration", &P::duration, "[s]");
  c.def_property_readonly("start_pose", [](const P& p) { return array(Isometry3<double>(p.startPose())); });
  c.def_property_readonly("end_pose", [](const P& p) { return array(Isometry3<double>(p.endPose())); });
}

Eigen::Quaterniond rotationOf(const py::handle& R, const char* name) {
  const Array a = shaped(R, name, {3, 3});
  const Eigen::Matrix3d M = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(a.data());
  if (!core::isRotation(M)) throw InvalidInput(name, "not a rotation matrix");
  return Eigen::Quaterniond(M);
}

}  // namespace

void bindTrajectory(py::module_& m) {
  py::class_<CartesianLimits<double>>(m, "CartesianLimits", "Translation and rotation limits (jerk inf: trapezoidal).")
      .def(py::init<>())
      .def_readwrite("linear_velocity", &CartesianLimits<double>::linear_velocity, "[m/s]")
      .def_readwrite("linear_acceleration", &CartesianLimits<double>::linear_acceleration, "[m/s^2]")
      .def_readwrite("linear_jerk", &CartesianLimits<double>::linear_jerk, "[m/s^3]")
      .def_readwrite("angular_velocity", &CartesianLimits<double>::angular_velocity, "[rad/s]")
      .def_readwrite("angular_acceleration", &CartesianLimits<double>::angular_acceleration, "[rad/s^2]")
      .def_readwrite("angular_jerk", &CartesianLimits<double>::angular_jerk, "[rad/s^3]");

  auto linear = py::class_<LinearMotion<double>>(m, "LinearMotion", "Eq. (3): a straight line with slerp, time-optimal or stretched.");
  linear.def(py::init([](const py::handle& T_a, const py::handle& T_b, const CartesianLimits<double>& limits,
                         const py::object& duration) {
               return duration.is_none() ? LinearMotion<double>(pose(T_a, "T_a"), pose(T_b, "T_b"), limits)
                                         : LinearMotion<double>(pose(T_a, "T_a"), pose(T_b, "T_b"), limits,
                                                                duration.cast<double>());
             }),
             py::arg("T_a"), py::arg("T_b"), py::arg("limits") = CartesianLimits<double>(), py::arg("duration") = py::none());
  samplers<LinearMotion<double>>(linear);

  auto spline = py::class_<PlanarSplineMotion<double>>(m, "PlanarSplineMotion",
                                                       "Eq. (4)-(5): a C2 spline in a plane, by arc length, time-optimal.");
  spline.def(py::init([](const py::handle& waypoints, const py::handle& R_start, const py::handle& R_end,
                         const CartesianLimits<double>& limits) {
               const Array w = Array::ensure(waypoints);
               if (!w || w.ndim() != 2 || w.shape(1) != 3 || w.shape(0) < 2)
                 throw py::value_error("waypoints: expected shape (n, 3) with n >= 2");
               std::vector<Eigen::Vector3d> pts;
               for (py::ssize_t i = 0; i < w.shape(0); ++i) pts.emplace_back(w.at(i, 0), w.at(i, 1), w.at(i, 2));
               return PlanarSplineMotion<double>(pts, rotationOf(R_start, "R_start"), rotationOf(R_end, "R_end"), limits);
             }),
             py::arg("waypoints"), py::arg("R_start"), py::arg("R_end"), py::arg("limits") = CartesianLimits<double>());
  samplers<PlanarSplineMotion<double>>(spline);

  py::class_<ForceWatch<double>>(m, "ForceWatch", "What a force-restricted motion watches and how it stops.")
      .def(py::init<>())
      .def_readwrite("threshold", &ForceWatch<double>::threshold, "stop when the measure exceeds this [N]")
      .def_property(
          "axis", [](const ForceWatch<double>& w) { return array(w.axis); },
          [](ForceWatch<double>& w, const py::handle& v) { w.axis = vec<3>(v, "axis"); },
          "measure along this axis (zero: the force's norm)")
      .def_readwrite("braking_deceleration", &ForceWatch<double>::braking_deceleration, "[m/s^2]")
      .def_readwrite("hysteresis", &ForceWatch<double>::hysteresis, "[N]")
      .def_readwrite("resume", &ForceWatch<double>::resume)
      .def_readwrite("max_force_age", &ForceWatch<double>::max_force_age, "cycles")
      .def_readwrite("cycle", &ForceWatch<double>::cycle, "[s]");

  auto force = py::class_<ForceRestrictedMotion<double>>(m, "ForceRestrictedMotion",
                                                         "Eq. (6): a line that brakes when the watched force exceeds a threshold.");
  force.def(py::init([](const py::handle& T_a, const py::handle& T_b, const CartesianLimits<double>& limits,
                        const ForceWatch<double>& watch) {
              return ForceRestrictedMotion<double>(pose(T_a, "T_a"), pose(T_b, "T_b"), limits, watch);
            }),
            py::arg("T_a"), py::arg("T_b"), py::arg("limits") = CartesianLimits<double>(), py::arg("watch") = ForceWatch<double>())
      .def("step", [](ForceRestrictedMotion<double>& p, double t, const py::handle& f, double force_time) {
        core::ForceSample<double> fs;
        fs.t = force_time;
        fs.value = vec<3>(f, "force");
        Sample s;
        const Status st = p.step(t, fs, s);
        if (st != Status::kOk && st != Status::kThresholdReached) check(st, "ForceRestrictedMotion.step");
        return py::make_tuple(st, sampleDict(s));
      }, py::arg("t"), py::arg("force"), py::arg("force_time"),
           "One control cycle with the measured force [N] taken at force_time [s]: (Status.OK while following the "
           "line or Status.THRESHOLD_REACHED once the watch has triggered, the commanded sample); other statuses raise.")
      .def_property_readonly("stopped", &ForceRestrictedMotion<double>::stopped, "the watch has stopped the motion");
  samplers<ForceRestrictedMotion<double>>(force);

  py::class_<CircularNeedle<double>>(m, "CircularNeedle", "A circular needle and its grasp.")
      .def(py::init<>())
      .def_readwrite("radius", &CircularNeedle<double>::radius, "[m]")
      .def_readwrite("arc_angle", &CircularNeedle<double>::arc_angle, "[rad]")
      .def_property(
          "T_tip_needle", [](const CircularNeedle<double>& n) { return array(n.T_tip_needle); },
          [](CircularNeedle<double>& n, const py::handle& T) { n.T_tip_needle = pose(T, "T_tip_needle"); });
  py::class_<StitchSite<double>>(m, "StitchSite", "Where the needle goes in.")
      .def(py::init<>())
      .def_property(
          "entry", [](const StitchSite<double>& s) { return array(s.entry); },
          [](StitchSite<double>& s, const py::handle& v) { s.entry = vec<3>(v, "entry"); })
      .def_property(
          "normal", [](const StitchSite<double>& s) { return array(s.normal); },
          [](StitchSite<double>& s, const py::handle& v) { s.normal = vec<3>(v, "normal"); })
      .def_property(
          "direction", [](const StitchSite<double>& s) { return array(s.direction); },
          [](StitchSite<double>& s, const py::handle& v) { s.direction = vec<3>(v, "direction"); })
      .def_readwrite("bite_depth", &StitchSite<double>::bite_depth, "[m]");
  m.def("needle_entry_pose", [](const CircularNeedle<double>& n, const StitchSite<double>& s) {
    return array(needleEntryPose(n, s));
  }, py::arg("needle"), py::arg("site"), "The tool-tip pose T_world_tip (4x4) with the needle's point on the entry.");
  py::class_<ProfileLimits<double>>(m, "ProfileLimits", "Velocity, acceleration, jerk of a path coordinate.")
      .def(py::init([](double v, double a, double j) { return ProfileLimits<double>{v, a, j}; }), py::arg("velocity"),
           py::arg("acceleration"), py::arg("jerk") = std::numeric_limits<double>::infinity())
      .def_readwrite("velocity", &ProfileLimits<double>::velocity)
      .def_readwrite("acceleration", &ProfileLimits<double>::acceleration)
      .def_readwrite("jerk", &ProfileLimits<double>::jerk);
  auto needle = py::class_<NeedleArcMotion<double>>(m, "NeedleArcMotion", "The needle turned about its own centre through the tissue.");
  needle.def(py::init([](const py::handle& T_entry, const CircularNeedle<double>& n, const py::handle& normal,
                         const ProfileLimits<double>& limits, const ForceWatch<double>& watch, double exit_margin) {
               return NeedleArcMotion<double>(pose(T_entry, "T_world_tip_entry"), n, vec<3>(normal, "surface_normal"),
                                              limits, watch, exit_margin);
             }),
             py::arg("T_world_tip_entry"), py::arg("needle"), py::arg("surface_normal"), py::arg("limits"),
             py::arg("watch") = ForceWatch<double>(), py::arg("exit_margin") = 0.002);
  samplers<NeedleArcMotion<double>>(needle);
}

}  // namespace fulcrum::python
