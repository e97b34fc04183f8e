// fulcrum.kinematics: robot models, OPW forward and inverse (one pose and batches), branch choice,
// the trocar, arms, the four-arm system configuration.
#include <string>
#include <vector>

#include <pybind11/stl.h>

#include "common.hpp"
#include "fulcrum/kinematics.hpp"

namespace fulcrum::python {
namespace {

using namespace kinematics;  // NOLINT(google-build-using-namespace): binding TU

py::array_t<double> sixOf(const std::array<double, 6>& a) {
  py::array_t<double> out(6);
  for (int i = 0; i < 6; ++i) out.mutable_at(i) = a[static_cast<std::size_t>(i)];
  return out;
}

std::array<double, 6> arrayOf(const py::handle& obj, const char* name) {
  const JointVector<double> v = vec<6>(obj, name);
  std::array<double, 6> a{};
  for (int i = 0; i < 6; ++i) a[static_cast<std::size_t>(i)] = v(i);
  return a;
}

/// The branches of `inverse` as arrays.
struct PySolutions {
  OpwSolutions<double> s;
  [[nodiscard]] py::array_t<double> q() const {
    py::array_t<double> a({8, 6});
    for (int b = 0; b < 8; ++b)
      for (int j = 0; j < 6; ++j) a.mutable_at(b, j) = s.q[static_cast<std::size_t>(b)](j);
    return a;
  }
  [[nodiscard]] py::array_t<bool> valid() const {
    py::array_t<bool> a(8);
    for (int b = 0; b < 8; ++b) a.mutable_at(b) = s.valid[static_cast<std::size_t>(b)];
    return a;
  }
  [[nodiscard]] py::array_t<double> measure(int which) const {
    py::array_t<double> a(8);
    for (int b = 0; b < 8; ++b) {
      const OpwSingularity<double>& g = s.singularity[static_cast<std::size_t>(b)];
      a.mutable_at(b) = which == 0 ? g.wrist : which == 1 ? g.shoulder : g.elbow;
    }
    return a;
  }
};

py::tuple armJoints(const ArmJoints<double>& q) { return py::make_tuple(array(q.robot), array(q.instrument)); }

ArmJoints<double> armJointsOf(const py::handle& robot, const py::handle& instrument) {
  ArmJoints<double> q;
  q.robot = vec<6>(robot, "q_robot");
  q.instrument = vec<4>(instrument, "q_instrument");
  return q;
}

}  // namespace

void bindKinematics(py::module_& m) {
  // ---- geometry, limits, robot models ----------------------------------------------------------
  py::class_<OpwParams<double>>(m, "OpwParams", "OPW geometry of a 6R arm [m, rad]: theta = sign*q - offset.")
      .def(py::init<>())
      .def_readwrite("a1", &OpwParams<double>::a1)
      .def_readwrite("a2", &OpwParams<double>::a2)
      .def_readwrite("b", &OpwParams<double>::b)
      .def_readwrite("c1", &OpwParams<double>::c1)
      .def_readwrite("c2", &OpwParams<double>::c2)
      .def_readwrite("c3", &OpwParams<double>::c3)
      .def_readwrite("c4", &OpwParams<double>::c4)
      .def_property(
          "offsets", [](const OpwParams<double>& p) { return sixOf(p.offsets); },
          [](OpwParams<double>& p, const py::handle& v) { p.offsets = arrayOf(v, "offsets"); })
      .def_property(
          "signs", [](const OpwParams<double>& p) { return sixOf(p.signs); },
          [](OpwParams<double>& p, const py::handle& v) { p.signs = arrayOf(v, "signs"); })
      .def("validate", [](const OpwParams<double>& p) { validate(p); },
           "Raises InvalidInput naming the parameter (non-finite, c2 or c3 not positive, ...).");

  py::class_<JointLimits<double, 6>>(m, "JointLimits", "Lower and upper joint limits [rad] of six joints.")
      .def(py::init([](const py::handle& lower, const py::handle& upper) {
             JointLimits<double, 6> l;
             l.lower = vec<6>(lower, "lower");
             l.upper = vec<6>(upper, "upper");
             return l;
           }),
           py::arg("lower"), py::arg("upper"))
      .def_property(
          "lower", [](const JointLimits<double, 6>& l) { return array(l.lower); },
          [](JointLimits<double, 6>& l, const py::handle& v) { l.lower = vec<6>(v, "lower"); })
      .def_property(
          "upper", [](const JointLimits<double, 6>& l) { return array(l.upper); },
          [](JointLimits<double, 6>& l, const py::handle& v) { l.upper = vec<6>(v, "upper"); })
      .def(
          "contains",
          [](const JointLimits<double, 6>& l, const py::handle& q, double slack) {
            return l.contains(vec<6>(q, "q"), slack);
          },
          py::arg("q"), py::arg("slack") = 0.0, "True if every joint lies within [lower - slack, upper + slack].");

  py::class_<RobotModel>(m, "RobotModel", "One industrial arm: geometry, limits, rated speeds, home, provenance.")
      .def_readwrite("name", &RobotModel::name)
      .def_readwrite("geometry", &RobotModel::geometry)
      .def_readwrite("limits", &RobotModel::limits)
      .def_property(
          "rated_speed", [](const RobotModel& r) { return array(r.rated_speed); },
          [](RobotModel& r, const py::handle& v) { r.rated_speed = vec<6>(v, "rated_speed"); })
      .def_property(
          "home", [](const RobotModel& r) { return array(r.home); },
          [](RobotModel& r, const py::handle& v) { r.home = vec<6>(v, "home"); })
      .def_readwrite("provenance", &RobotModel::provenance)
      .def("validate", [](const RobotModel& r) { validate(r); }, "Raises InvalidInput naming the field.");
  m.def("robot_model", [](const std::string& name) { return robotModel(name); }, py::arg("name"),
        "The model of a known robot ('rv6sl', 'rv6s', 'irb2400', 'kr6r700', 'tx40', 'r2000ib').");
  m.def("known_robots", [] {
    std::vector<std::string> names;
    for (std::string_view k : kKnownRobots) names.emplace_back(k);
    return names;
  }, "The names robot_model knows.");

  // ---- forward and inverse ----------------------------------------------------------------------
  m.def("forward_status", [](const OpwParams<double>& p, const py::handle& q) {
    Isometry3<double> T = Isometry3<double>::Identity();
    const Status s = forward(p, vec<6>(q, "q"), T);
    return py::make_tuple(s, s == Status::kOk ? py::object(array(T)) : py::object(py::none()));
  }, py::arg("params"), py::arg("q"), "forward without exceptions: (Status, 4x4 pose or None).");
  m.def("forward", [](const OpwParams<double>& p, const py::handle& q) {
    Isometry3<double> T;
    check(forward(p, vec<6>(q, "q"), T), "forward");
    return array(T);
  }, py::arg("params"), py::arg("q"), "The flange pose T_base_flange (4x4) of joint angles q (6,) [rad].");

  py::class_<PySolutions>(m, "OpwSolutions", "The 8 branches of inverse: q (8, 6), valid (8,), singularity measures.")
      .def_property_readonly("q", &PySolutions::q, "joint angles (8, 6) [rad], wrapped to (-pi, pi]; zeros where invalid")
      .def_property_readonly("valid", &PySolutions::valid, "(8,) bool: branch i reaches the pose")
      .def_property_readonly("wrist", [](const PySolutions& s) { return s.measure(0); }, "|sin theta5| per branch")
      .def_property_readonly("shoulder", [](const PySolutions& s) { return s.measure(1); },
                             "wrist centre's distance from the J1 axis beyond b [m]")
      .def_property_readonly("elbow", [](const PySolutions& s) { return s.measure(2); }, "1 - |cos phi| per branch")
      .def_property_readonly("count", [](const PySolutions& s) { return s.s.count(); }, "number of valid branches");
  const auto inverseOf = [](const OpwParams<double>& p, const py::handle& T, const py::object& seed, PySolutions& out) {
    const JointVector<double> q0 = seed.is_none() ? JointVector<double>::Zero().eval() : vec<6>(seed, "seed");
    return inverse(p, pose(T, "T_base_flange"), q0, out.s);
  };
  m.def("inverse_status", [inverseOf](const OpwParams<double>& p, const py::handle& T, const py::object& seed) {
    PySolutions out;
    const Status s = inverseOf(p, T, seed, out);
    return py::make_tuple(s, s == Status::kOk ? py::cast(out) : py::object(py::none()));
  }, py::arg("params"), py::arg("T_base_flange"), py::arg("seed") = py::none(),
        "inverse without exceptions: (Status, OpwSolutions or None).");
  m.def("inverse", [inverseOf](const OpwParams<double>& p, const py::handle& T, const py::object& seed) {
    PySolutions out;
    check(inverseOf(p, T, seed, out), "inverse");
    return out;
  }, py::arg("params"), py::arg("T_base_flange"), py::arg("seed") = py::none(),
        "All 8 closed-form branches of a flange pose (4x4); seed (6,) fills free joints at singularities.");
  m.def("inverse_batch", [](const OpwParams<double>& p, const py::handle& poses) {
    const Array a = Array::ensure(poses);
    if (!a || a.ndim() != 3 || a.shape(1) != 4 || a.shape(2) != 4)
      throw py::value_error("T_base_flange: expected shape (n, 4, 4)");
    const py::ssize_t n = a.shape(0);
    py::array_t<double> q({n, py::ssize_t(8), py::ssize_t(6)});
    py::array_t<bool> valid({n, py::ssize_t(8)});
    py::array_t<std::uint16_t> status(n);
    const double* in = a.data();
    double* qo = q.mutable_data();
    bool* vo = valid.mutable_data();
    std::uint16_t* so = status.mutable_data();
    {
      py::gil_scoped_release release;
      OpwSolutions<double> s;
      const JointVector<double> zero = JointVector<double>::Zero();
      for (py::ssize_t k = 0; k < n; ++k) {
        Isometry3<double> T;
        T.matrix() = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(in + 16 * k);
        const Status st = inverse(p, T, zero, s);
        so[k] = static_cast<std::uint16_t>(st);
        for (int b = 0; b < 8; ++b) {
          const bool ok = st == Status::kOk && s.valid[static_cast<std::size_t>(b)];
          vo[8 * k + b] = ok;
          for (int j = 0; j < 6; ++j) qo[48 * k + 6 * b + j] = ok ? s.q[static_cast<std::size_t>(b)](j) : 0.0;
        }
      }
    }
    return py::make_tuple(q, valid, status);
  }, py::arg("params"), py::arg("T_base_flange"),
        "inverse over n poses (n, 4, 4) in one call, without the GIL: (q (n, 8, 6), valid (n, 8), status (n,) "
        "as Status codes). Never raises for a pose: an unreachable one has status UNREACHABLE and no valid branch.");
  m.def("nearest", [](const PySolutions& sol, const JointLimits<double, 6>& limits, const py::handle& seed,
                      const py::object& weights) {
    JointVector<double> q;
    int branch = -1;
    const JointWeights<double, 6> w = weights.is_none() ? JointWeights<double, 6>::Ones().eval() : vec<6>(weights, "weights");
    check(nearest(sol.s, limits, vec<6>(seed, "seed"), w, q, &branch), "nearest");
    return py::make_tuple(array(q), branch);
  }, py::arg("solutions"), py::arg("limits"), py::arg("seed"), py::arg("weights") = py::none(),
        "The in-limit branch nearest the seed (every joint at its nearest 2 pi copy): (q (6,), branch).");

  // ---- instrument, trocar, arm --------------------------------------------------------------------
  py::class_<InstrumentParams<double>>(m, "InstrumentParams", "A wristed instrument: lengths [m] and joint limits [rad].")
      .def(py::init<>())
      .def_readwrite("shaft_length", &InstrumentParams<double>::shaft_length)
      .def_readwrite("pitch_to_yaw", &InstrumentParams<double>::pitch_to_yaw)
      .def_readwrite("yaw_to_tip", &InstrumentParams<double>::yaw_to_tip)
      .def_property(
          "lower", [](const InstrumentParams<double>& p) { return array(p.limits.lower); },
          [](InstrumentParams<double>& p, const py::handle& v) { p.limits.lower = vec<4>(v, "lower"); })
      .def_property(
          "upper", [](const InstrumentParams<double>& p) { return array(p.limits.upper); },
          [](InstrumentParams<double>& p, const py::handle& v) { p.limits.upper = vec<4>(v, "upper"); });

  py::class_<Trocar<double>>(m, "Trocar", "A trocar port: the fulcrum [m] and the insertion bounds [m].")
      .def(py::init([](const py::handle& fulcrum, double min_depth, double min_outside) {
             Trocar<double> t;
             t.p_world_fulcrum = vec<3>(fulcrum, "fulcrum");
             t.min_depth = min_depth;
             t.min_outside = min_outside;
             return t;
           }),
           py::arg("fulcrum"), py::arg("min_depth") = 0.02, py::arg("min_outside") = 0.05)
      .def_property(
          "fulcrum", [](const Trocar<double>& t) { return array(t.p_world_fulcrum); },
          [](Trocar<double>& t, const py::handle& v) { t.p_world_fulcrum = vec<3>(v, "fulcrum"); })
      .def_readwrite("min_depth", &Trocar<double>::min_depth)
      .def_readwrite("min_outside", &Trocar<double>::min_outside)
      .def("straight_tip", [](const Trocar<double>& t, const py::handle& p) {
        Isometry3<double> T;
        check(t.straightTip(vec<3>(p, "p_world_tip"), T), "straight_tip");
        return array(T);
      }, py::arg("p_world_tip"), "The tip pose (4x4) with the wrist straight and the tip at p, z from the fulcrum.");

  py::class_<RcmSolution<double>>(m, "RcmSolution", "The instrument configuration through the fulcrum.")
      .def_property_readonly("R_world_shaft", [](const RcmSolution<double>& r) { return array2(r.R_world_shaft); })
      .def_property_readonly("p_world_pitch", [](const RcmSolution<double>& r) { return array(r.p_world_pitch); })
      .def_readonly("depth", &RcmSolution<double>::depth)
      .def_readonly("pitch", &RcmSolution<double>::pitch)
      .def_readonly("yaw", &RcmSolution<double>::yaw);
  m.def("solve_rcm", [](const Trocar<double>& t, const InstrumentParams<double>& ins, const py::handle& T) {
    RcmSolution<double> r;
    check(solveRcm(t, ins, pose(T, "T_world_tip"), r), "solve_rcm");
    return r;
  }, py::arg("trocar"), py::arg("instrument"), py::arg("T_world_tip"),
        "The virtual-RCM construction: shaft through the fulcrum, wrist pitch and yaw for a tip pose.");

  py::class_<ArmOptions<double>>(m, "ArmOptions", "Options of Arm.solve.")
      .def(py::init<>())
      .def_readwrite("max_joint_step", &ArmOptions<double>::max_joint_step,
                     "largest allowed change of a robot joint from the seed [rad] (inf: any)");

  py::class_<Arm<double>>(m, "Arm", "One arm: base pose, robot, mount, wristed instrument, trocar.")
      .def(py::init([](const py::handle& T_world_base, const OpwParams<double>& robot, const JointLimits<double, 6>& limits,
                       const py::handle& T_flange_mount, const InstrumentParams<double>& instrument,
                       const Trocar<double>& trocar, const ArmOptions<double>& options) {
             return Arm<double>(pose(T_world_base, "T_world_base"), robot, limits, pose(T_flange_mount, "T_flange_mount"),
                                instrument, trocar, options);
           }),
           py::arg("T_world_base"), py::arg("robot"), py::arg("limits"), py::arg("T_flange_mount"), py::arg("instrument"),
           py::arg("trocar"), py::arg("options") = ArmOptions<double>())
      .def("solve", [](const Arm<double>& a, const py::handle& T, double jaw, const py::handle& seed_robot,
                       const py::handle& seed_instrument) {
        ArmJoints<double> q;
        check(a.solve(pose(T, "T_world_tip"), jaw, armJointsOf(seed_robot, seed_instrument), q), "Arm.solve");
        return armJoints(q);
      }, py::arg("T_world_tip"), py::arg("jaw"), py::arg("seed_robot"), py::arg("seed_instrument"),
           "Joints (q_robot (6,), q_instrument (4,)) putting the tip at a pose with the shaft through the fulcrum.")
      .def("solve_status", [](const Arm<double>& a, const py::handle& T, double jaw, const py::handle& seed_robot,
                              const py::handle& seed_instrument) {
        ArmJoints<double> q;
        const Status s = a.solve(pose(T, "T_world_tip"), jaw, armJointsOf(seed_robot, seed_instrument), q);
        return py::make_tuple(s, s == Status::kOk ? py::object(armJoints(q)) : py::object(py::none()));
      }, py::arg("T_world_tip"), py::arg("jaw"), py::arg("seed_robot"), py::arg("seed_instrument"),
           "solve without exceptions: (Status, (q_robot, q_instrument) or None).")
      .def("forward", [](const Arm<double>& a, const py::handle& q_robot, const py::handle& q_instrument) {
        Isometry3<double> T;
        check(a.forward(armJointsOf(q_robot, q_instrument), T), "Arm.forward");
        return array(T);
      }, py::arg("q_robot"), py::arg("q_instrument"), "The tip pose T_world_tip (4x4).")
      .def("fulcrum_error", [](const Arm<double>& a, const py::handle& q_robot, const py::handle& q_instrument) {
        double e = 0;
        check(a.fulcrumError(armJointsOf(q_robot, q_instrument), e), "Arm.fulcrum_error");
        return e;
      }, py::arg("q_robot"), py::arg("q_instrument"), "Distance from the fulcrum to the shaft line [m].")
      .def_property_readonly("trocar", &Arm<double>::trocar)
      .def_property_readonly("robot", &Arm<double>::robot)
      .def_property_readonly("limits", &Arm<double>::limits)
      .def_property_readonly("instrument", &Arm<double>::instrument)
      .def_property_readonly("T_world_base", [](const Arm<double>& a) { return array(a.baseInWorld()); });

  // ---- the system -----------------------------------------------------------------------------------
  py::class_<ArmConfig>(m, "ArmConfig", "One arm of the gantry as the system file describes it.")
      .def_readonly("name", &ArmConfig::name)
      .def_property_readonly("tool", [](const ArmConfig& a) { return a.tool == ToolKind::kEndoscope ? "endoscope" : "instrument"; })
      .def_readonly("robot", &ArmConfig::robot)
      .def_property_readonly("T_world_base", [](const ArmConfig& a) { return array(a.T_world_base); })
      .def_property_readonly("T_flange_mount", [](const ArmConfig& a) { return array(a.T_flange_mount); })
      .def_readonly("instrument", &ArmConfig::instrument)
      .def_readonly("trocar", &ArmConfig::trocar)
      .def_property_readonly("port_axis", [](const ArmConfig& a) { return array(a.port_axis); })
      .def_property_readonly("home", [](const ArmConfig& a) { return armJoints(a.home); });
  py::class_<SystemConfig>(m, "SystemConfig", "The four-arm gantry: arms with bases, robots, instruments, trocars.")
      .def_static("paper_default", &SystemConfig::paperDefault, "The layout of [Paper] Fig. 1 (illustrative numbers).")
      .def_readonly("arms", &SystemConfig::arms)
      .def("endoscope_index", &SystemConfig::endoscopeIndex)
      .def("index_of", &SystemConfig::indexOf, py::arg("name"))
      .def("arm", &SystemConfig::arm, py::arg("name"), py::return_value_policy::copy)
      .def("make_arm", [](const SystemConfig& c, const std::string& name) { return c.makeArm(name); }, py::arg("name"),
           "The Arm of a named arm.");
}

}  // namespace fulcrum::python
