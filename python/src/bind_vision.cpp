// fulcrum.vision: pinhole cameras with plumb_bob distortion, the stereo rig and triangulation, the
// interaction matrices of eq. (16) and (18), and both control laws (the generic truncated
// pseudo-inverse law of eq. (17) and the structured one-point stereo law).
#include <string>
#include <utility>

#include <pybind11/stl.h>

#include "common.hpp"
#include "fulcrum/vision.hpp"

namespace fulcrum::python {
namespace {

using namespace vision;  // NOLINT(google-build-using-namespace): binding TU
using Camera = PinholeCamera<double>;
using Rig = StereoRig<double>;

/// The generic law for an R×6 interaction matrix (fixed sizes: 1 to 4 points, or a stereo point).
template <int R>
std::pair<Status, std::pair<py::array_t<double>, int>> ibvs(const Array& L, const Array& e, const LawOptions<double>& o,
                                                            bool stereo_point) {
  const Eigen::Matrix<double, R, 6> Lm = Eigen::Map<const Eigen::Matrix<double, R, 6, Eigen::RowMajor>>(L.data());
  const Eigen::Matrix<double, R, 1> em = Eigen::Map<const Eigen::Matrix<double, R, 1>>(e.data());
  core::Twist<double> xi;
  int rank = 0;
  Status s = Status::kOk;
  if constexpr (R == 4) {
    s = stereo_point ? ibvsVelocity(StereoPointInteraction<double>(Lm), em, o, xi, &rank) : ibvsVelocity(Lm, em, o, xi, &rank);
  } else {
    s = ibvsVelocity(Lm, em, o, xi, &rank);
  }
  return {s, {array(xi), rank}};
}

std::pair<Status, std::pair<py::array_t<double>, int>> ibvsAny(const py::handle& L_obj, const py::handle& e_obj,
                                                               const LawOptions<double>& o, bool stereo_point) {
  const Array L = Array::ensure(L_obj);
  if (!L || L.ndim() != 2 || L.shape(1) != 6) throw py::value_error("L: expected an (R, 6) array");
  const py::ssize_t r = L.shape(0);
  const Array e = shaped(e_obj, "e", {r});
  if (stereo_point && r != 4) throw py::value_error("L: stereo_point needs the (4, 6) matrix of one point, got " + std::to_string(r) + " rows");
  switch (r) {
    case 2: return ibvs<2>(L, e, o, false);
    case 4: return ibvs<4>(L, e, o, stereo_point);
    case 6: return ibvs<6>(L, e, o, false);
    case 8: return ibvs<8>(L, e, o, false);
    default: throw py::value_error("L: R must be 2, 4, 6 or 8 rows (1 to 4 image points), got " + std::to_string(r));
  }
}

/// A 4×4 rigid transform, or InvalidInput naming it (a rig's extrinsic must be rigid).
Eigen::Isometry3d rigid(const py::handle& obj, const char* name) {
  Eigen::Isometry3d T = pose(obj, name);
  if (!core::isRigid(T) || T.matrix().row(3) != Eigen::RowVector4d(0, 0, 0, 1)) throw InvalidInput(name, "is not a rigid transform (finite, orthonormal rotation, last row 0 0 0 1)");
  return T;
}

Eigen::Vector2d vec2(const py::handle& obj, const char* name) { return vec<2>(obj, name); }

}  // namespace

void bindVision(py::module_& m) {
  py::class_<Camera>(m, "PinholeCamera", "A pinhole camera with the OpenCV / ROS plumb_bob distortion (k1, k2, p1, p2, k3).")
      .def(py::init<>())
      .def_readwrite("fx", &Camera::fx, "[px]")
      .def_readwrite("fy", &Camera::fy, "[px]")
      .def_readwrite("cx", &Camera::cx, "[px]")
      .def_readwrite("cy", &Camera::cy, "[px]")
      .def_readwrite("k1", &Camera::k1)
      .def_readwrite("k2", &Camera::k2)
      .def_readwrite("p1", &Camera::p1)
      .def_readwrite("p2", &Camera::p2)
      .def_readwrite("k3", &Camera::k3)
      .def_readwrite("width", &Camera::width, "[px]")
      .def_readwrite("height", &Camera::height, "[px]")
      .def("distort", [](const Camera& c, const py::handle& x) { return array(c.distort(vec2(x, "x"))); }, py::arg("x"),
           "Distorted normalised coordinates of undistorted ones.")
      .def("project_status", [](const Camera& c, const py::handle& p) {
        Eigen::Vector2d px = Eigen::Vector2d::Zero();
        const Status s = c.project(vec<3>(p, "p_cam"), px);
        return std::make_pair(s, array(px));
      }, py::arg("p_cam"), "(Status, pixel): OUT_OF_RANGE outside the image (the pixel is still given).")
      .def("project", [](const Camera& c, const py::handle& p) {
        Eigen::Vector2d px;
        const Status s = c.project(vec<3>(p, "p_cam"), px);
        if (s != Status::kOutOfRange) check(s, "project");
        return array(px);
      }, py::arg("p_cam"), "The pixel [px] of a point in the camera frame [m] (z forward; may lie outside the image).")
      .def("in_image", [](const Camera& c, const py::handle& px) { return c.inImage(vec2(px, "pixel")); }, py::arg("pixel"))
      .def("normalize", [](const Camera& c, const py::handle& px) {
        Eigen::Vector2d x;
        check(c.normalize(vec2(px, "pixel"), x), "normalize");
        return array(x);
      }, py::arg("pixel"), "Undistorted normalised coordinates of a pixel (Newton on the distortion).");

  py::class_<Rig>(m, "StereoRig", "A calibrated stereo endoscope: left, right and T_R_L (left -> right coordinates).")
      .def(py::init<>())
      .def_readwrite("left", &Rig::left)
      .def_readwrite("right", &Rig::right)
      .def_property("T_R_L", [](const Rig& r) { return array(r.T_R_L); },
                    [](Rig& r, const py::handle& T) { r.T_R_L = rigid(T, "T_R_L"); }, "(4, 4)")
      .def("triangulate_midpoint", [](const Rig& r, const py::handle& xl, const py::handle& xr) {
        Eigen::Vector3d P;
        check(r.triangulateMidpoint(vec2(xl, "xl"), vec2(xr, "xr"), P), "triangulate_midpoint");
        return array(P);
      }, py::arg("xl"), py::arg("xr"), "The point [m, left frame] closest to both rays of normalised coordinates.")
      .def("triangulate_linear", [](const Rig& r, const py::handle& xl, const py::handle& xr) {
        Eigen::Vector3d P;
        check(r.triangulateLinear(vec2(xl, "xl"), vec2(xr, "xr"), P), "triangulate_linear");
        return array(P);
      }, py::arg("xl"), py::arg("xr"), "Linear (DLT) triangulation [m, left frame].")
      .def("reprojection_error", [](const Rig& r, const py::handle& P, const py::handle& pl, const py::handle& pr) {
        double rms = 0.0;
        check(r.reprojectionError(vec<3>(P, "P_left"), vec2(pl, "pixel_l"), vec2(pr, "pixel_r"), rms), "reprojection_error");
        return rms;
      }, py::arg("P_left"), py::arg("pixel_l"), py::arg("pixel_r"), "RMS reprojection error [px].");

  m.def("point_interaction", [](double x, double y, double Z) {
    PointInteraction<double> L;
    check(pointInteraction(x, y, Z, L), "point_interaction");
    return array2(L);
  }, py::arg("x"), py::arg("y"), py::arg("Z"), "(2, 6) interaction matrix of an image point at depth Z [m] (eq. 16).");
  m.def("stereo_interaction", [](const py::handle& xl, double Zl, const py::handle& xr, double Zr, const py::handle& T) {
    core::Matrix6<double> V;
    check(core::twistTransform(rigid(T, "T_R_L"), V), "stereo_interaction");
    Eigen::Matrix<double, 4, 6> L;
    check(stereoInteraction(vec2(xl, "xl"), Zl, vec2(xr, "xr"), Zr, V, L), "stereo_interaction");
    return array2(L);
  }, py::arg("xl"), py::arg("Zl"), py::arg("xr"), py::arg("Zr"), py::arg("T_R_L"),
        "(4, 6) stacked stereo interaction matrix of one point (eq. 18), twist in the left-camera frame (rank 3).");
  m.def("stacked_interaction", [](const py::handle& x_obj, const py::handle& Z_obj) {
    const Array x = Array::ensure(x_obj);
    if (!x || x.ndim() != 2 || x.shape(1) != 2) throw py::value_error("x: expected an (N, 2) array");
    const Array Z = shaped(Z_obj, "Z", {x.shape(0)});
    py::array_t<double> out({2 * x.shape(0), py::ssize_t(6)});
    for (py::ssize_t i = 0; i < x.shape(0); ++i) {
      PointInteraction<double> L;
      check(pointInteraction(x.at(i, 0), x.at(i, 1), Z.at(i), L), "stacked_interaction");
      for (int r = 0; r < 2; ++r)
        for (int c = 0; c < 6; ++c) out.mutable_at(2 * i + r, c) = L(r, c);
    }
    return out;
  }, py::arg("x"), py::arg("Z"), "(2N, 6) interaction matrix of N points in one camera.");

  py::class_<LawOptions<double>>(m, "LawOptions", "Gain and rank decision of the generic law.")
      .def(py::init<>())
      .def_readwrite("gain", &LawOptions<double>::gain, "lambda [1/s]")
      .def_readwrite("relative_threshold", &LawOptions<double>::relative_threshold,
                     "singular values below this * sigma_max are dropped")
      .def_readwrite("rank", &LawOptions<double>::rank, ">= 0: keep exactly this many singular values");
  m.def("ibvs_velocity_status", &ibvsAny, py::arg("L"), py::arg("e"), py::arg("options") = LawOptions<double>{},
        py::arg("stereo_point") = false,
        "(Status, (twist (6,), rank used)): xi = -lambda L+ e (eq. 17); the twist is zero on failure.");
  m.def("ibvs_velocity", [](const py::handle& L, const py::handle& e, const LawOptions<double>& o, bool stereo_point) {
    auto [s, out] = ibvsAny(L, e, o, stereo_point);
    check(s, "ibvs_velocity");
    return out;
  }, py::arg("L"), py::arg("e"), py::arg("options") = LawOptions<double>{}, py::arg("stereo_point") = false,
        "(twist (6,), rank used) of the generic law, L (R, 6) with R in {2, 4, 6, 8}; stereo_point=True: L is one "
        "point's stereo matrix (eq. 18), rank 3 by construction, kept without a threshold (StereoPointInteraction).");
  m.def("stereo_point_velocity", [](const py::handle& P, const py::handle& e, const py::handle& T, double gain) {
    core::Twist<double> xi;
    check(stereoPointVelocity(vec<3>(P, "P_left"), vec<4>(e, "e"), rigid(T, "T_R_L"), gain, xi), "stereo_point_velocity");
    return array(xi);
  }, py::arg("P_left"), py::arg("e"), py::arg("T_R_L"), py::arg("gain"),
        "The structured one-point stereo law: the rig's twist (6,) in the left-camera frame, exactly rank 3.");
  using Refiner = StereoRotationRefiner<double>;
  py::class_<StereoRefinerOptions<double>>(m, "StereoRefinerOptions", "Prior and thresholds of StereoRotationRefiner.")
      .def(py::init<>())
      .def_readwrite("prior_angle", &StereoRefinerOptions<double>::prior_angle, "sigma of the prior on the correction [rad]")
      .def_readwrite("image_sigma", &StereoRefinerOptions<double>::image_sigma, "sigma of a right-image residual (normalised)")
      .def_readwrite("min_motion", &StereoRefinerOptions<double>::min_motion, "store after the tool moved this far [m]")
      .def_readwrite("max_angle", &StereoRefinerOptions<double>::max_angle, "larger corrections are refused [rad]")
      .def_readwrite("max_ray_angle", &StereoRefinerOptions<double>::max_ray_angle,
                     "chain points farther off the left ray are refused [rad]");
  py::class_<Refiner>(m, "StereoRotationRefiner",
                      "The right camera's rotation refined on line from a point (the tool tip) of known depth.")
      .def(py::init([](const py::handle& T, const StereoRefinerOptions<double>& o) { return Refiner(rigid(T, "T_R_L"), o); }),
           py::arg("T_R_L"), py::arg("options") = StereoRefinerOptions<double>{})
      .def("add", [](Refiner& r, const py::handle& P, const py::handle& xl, const py::handle& xr) {
        return r.add(vec<3>(P, "P_left"), vec2(xl, "x_left"), vec2(xr, "x_right"));
      }, py::arg("P_left"), py::arg("x_left"), py::arg("x_right"),
           "Adds an observation (chain point [m], normalised left and right points); the Status says whether it was used.")
      .def_property_readonly("refined", [](const Refiner& r) { return array(r.refined()); }, "refined T_R_L (4, 4)")
      .def_property_readonly("correction", [](const Refiner& r) { return array(r.correction()); }, "rotation vector [rad]")
      .def_property_readonly("count", &Refiner::count)
      .def("reset", &Refiner::reset);
  using Registration = RegistrationEstimator<double>;
  py::class_<RegistrationOptions<double>>(m, "RegistrationOptions", "Thresholds and prior of RegistrationEstimator.")
      .def(py::init<>())
      .def_readwrite("min_pairs", &RegistrationOptions<double>::min_pairs)
      .def_readwrite("min_spread", &RegistrationOptions<double>::min_spread, "[m]")
      .def_readwrite("min_motion", &RegistrationOptions<double>::min_motion, "[m]")
      .def_readwrite("prior_spread", &RegistrationOptions<double>::prior_spread, "half-width of the prior's virtual pairs [m]");
  py::class_<Registration>(m, "RegistrationEstimator", "A rigid registration P_observed ~ T P_model by Eigen's umeyama over the last 64 pairs.")
      .def(py::init<const RegistrationOptions<double>&>(), py::arg("options") = RegistrationOptions<double>{})
      .def("add", [](Registration& r, const py::handle& a, const py::handle& b) {
        return r.add(vec<3>(a, "P_model"), vec<3>(b, "P_observed"));
      }, py::arg("P_model"), py::arg("P_observed"), "Stores a pair; the Status says whether it was stored.")
      .def("estimate_status", [](const Registration& r) {
        core::Isometry3<double> T = core::Isometry3<double>::Identity();
        double rms = 0;
        const Status s = r.estimate(T, &rms);
        return std::make_pair(s, std::make_pair(array(T), rms));
      }, "(Status, (T (4, 4), RMS residual [m])).")
      .def("estimate", [](const Registration& r) {
        core::Isometry3<double> T = core::Isometry3<double>::Identity();
        double rms = 0;
        check(r.estimate(T, &rms), "RegistrationEstimator.estimate");
        return std::make_pair(array(T), rms);
      }, "(T (4, 4), RMS residual [m]); raises StatusError when there are too few pairs.")
      .def_property_readonly("count", &Registration::count)
      .def("reset", &Registration::reset);
  m.def("stereo_point_motion", [](const py::handle& P, const py::handle& e, const py::handle& T, double gain) {
    Eigen::Vector3d v;
    check(stereoPointMotion(vec<3>(P, "P_left"), vec<4>(e, "e"), rigid(T, "T_R_L"), gain, v), "stereo_point_motion");
    return array(v);
  }, py::arg("P_left"), py::arg("e"), py::arg("T_R_L"), py::arg("gain"),
        "The eye-to-hand form: the tool tip's commanded velocity (3,) [m/s] in the left-camera frame.");
}

}  // namespace fulcrum::python
