// fulcrum.io: the system configuration file and the JIGSAWS recordings, read into NumPy arrays.
#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <pybind11/stl.h>

#include "common.hpp"
#include "fulcrum/io.hpp"

namespace fulcrum::python {
namespace {

std::ifstream openFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InvalidInput(path, "cannot open file");
  return in;
}

py::dict manipulator(const io::JigsawsManipulator& m) {
  const auto n = static_cast<py::ssize_t>(m.position.size());
  py::array_t<double> R({n, py::ssize_t(3), py::ssize_t(3)});
  py::array_t<double> g(n);
  for (py::ssize_t i = 0; i < n; ++i) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) R.mutable_at(i, r, c) = m.rotation[static_cast<std::size_t>(i)](r, c);
    g.mutable_at(i) = m.gripper[static_cast<std::size_t>(i)];
  }
  py::dict d;
  d["position"] = rows3(m.position);
  d["rotation"] = R;
  d["linear_velocity"] = rows3(m.linear_velocity);
  d["angular_velocity"] = rows3(m.angular_velocity);
  d["gripper"] = g;
  return d;
}


/// An arm track from arrays; quaternions as (x, y, z, w) rows (Eigen's coeffs(), SciPy's from_quat).
io::ArmTrack armTrack(const std::string& name, const py::handle& time, const py::handle& position,
                      const py::handle& orientation, const py::handle& jaw, const py::handle& force) {
  io::ArmTrack a;
  a.name = name;
  a.time = doubles(time, "time");
  a.position = vectors3(position, "position");
  const Array q = Array::ensure(orientation);
  if (!q || q.ndim() != 2 || q.shape(1) != 4) throw py::value_error("orientation: expected an (n, 4) array of (x, y, z, w)");
  for (py::ssize_t i = 0; i < q.shape(0); ++i) a.orientation.emplace_back(q.at(i, 3), q.at(i, 0), q.at(i, 1), q.at(i, 2));
  a.jaw = doubles(jaw, "jaw");
  if (!force.is_none()) a.force = vectors3(force, "force");
  const std::size_t n = a.time.size();
  if (a.position.size() != n || a.orientation.size() != n || a.jaw.size() != n || (!a.force.empty() && a.force.size() != n))
    throw py::value_error("ArmTrack '" + name + "': time, position, orientation, jaw (and force) need as many rows");
  return a;
}

py::array_t<double> quaternions(const std::vector<Eigen::Quaterniond>& q) {
  py::array_t<double> a({static_cast<py::ssize_t>(q.size()), py::ssize_t(4)});
  for (std::size_t i = 0; i < q.size(); ++i)
    for (int j = 0; j < 4; ++j) a.mutable_at(static_cast<py::ssize_t>(i), j) = q[i].coeffs()(j);
  return a;
}

}  // namespace

void bindIo(py::module_& m) {
  py::class_<io::ArmTrack>(m, "ArmTrack",
                           "One arm's recording (io::ArmTrack): equally long columns, time strictly increasing.")
      .def(py::init(&armTrack), py::arg("name"), py::arg("time"), py::arg("position"), py::arg("orientation"),
           py::arg("jaw"), py::arg("force") = py::none(),
           "From arrays: time (n,) [s], position (n, 3) [m], orientation (n, 4) unit quaternions (x, y, z, w), "
           "jaw (n,) [rad], optional force (n, 3) [N].")
      .def_readwrite("name", &io::ArmTrack::name)
      .def_property_readonly("time", [](const io::ArmTrack& a) { return array(a.time); }, "(n,) [s]")
      .def_property_readonly("position", [](const io::ArmTrack& a) { return rows3(a.position); }, "(n, 3) tool tip [m]")
      .def_property_readonly("orientation", [](const io::ArmTrack& a) { return quaternions(a.orientation); },
                             "(n, 4) quaternions (x, y, z, w)")
      .def_property_readonly("jaw", [](const io::ArmTrack& a) { return array(a.jaw); }, "(n,) jaw angle [rad]")
      .def_property_readonly("force", [](const io::ArmTrack& a) { return rows3(a.force); }, "(n, 3) tip force [N]; (0, 3) without")
      .def("__len__", &io::ArmTrack::size)
      .def("__repr__", [](const io::ArmTrack& a) {
        return "<fulcrum.io.ArmTrack '" + a.name + "' " + std::to_string(a.size()) + " samples>";
      });
  py::class_<io::Demonstration>(m, "Demonstration", "A demonstration (io::Demonstration): one track per arm.")
      .def(py::init([](std::vector<io::ArmTrack> arms) { return io::Demonstration{std::move(arms)}; }),
           py::arg("arms") = std::vector<io::ArmTrack>{})
      .def_readwrite("arms", &io::Demonstration::arms, "The tracks (a copy on reading; assign a list to change them).")
      .def("arm", [](const io::Demonstration& d, const std::string& name) -> py::object {
        const io::ArmTrack* a = d.arm(name);
        return a ? py::cast(*a) : py::none();
      }, py::arg("name"), "The track of that name, or None.")
      .def("__repr__", [](const io::Demonstration& d) {
        std::string s = "<fulcrum.io.Demonstration";
        for (const io::ArmTrack& a : d.arms) s += " '" + a.name + "'";
        return s + ">";
      });
  m.def("read_demonstration_csv", [](const std::string& path) {
    std::ifstream in = openFile(path);
    return io::readDemonstrationCsv(in, path);
  }, py::arg("path"), "fulcrum's demonstration CSV (\"# fulcrum demonstration v1\"); InvalidInput names file:line.");
  m.def("write_demonstration_csv", [](const io::Demonstration& d, const std::string& path) {
    std::ostringstream text;
    io::writeDemonstrationCsv(text, d);  // throws before anything is written
    std::ofstream out(path);
    if (!(out << text.str())) throw InvalidInput(path, "cannot be written");
  }, py::arg("demo"), py::arg("path"), "Writes the CSV (shortest round-trip decimals: reads back bit for bit).");
  m.def("read_jigsaws_demonstration", [](const std::string& path, double rate, bool masters) {
    std::ifstream in = openFile(path);
    const io::JigsawsKinematics k = io::readJigsawsKinematics(in, path, rate);
    return masters ? k.masters() : k.slaves();
  }, py::arg("path"), py::arg("rate") = 30.0, py::arg("masters") = false,
        "A JIGSAWS kinematics file as a two-arm Demonstration ('left', 'right'): the slave (patient-side) "
        "arms, or the master arms.");
  m.def("parse_system_config", &io::parseSystemConfig, py::arg("text"), py::arg("source") = "<string>",
        "A SystemConfig from JSON text; InvalidInput names source:line:column: path.");
  m.def("load_system_config", &io::loadSystemConfig, py::arg("path"), "A SystemConfig from a file.");
  m.def("system_config_json", [](const kinematics::SystemConfig& c) { return io::toJson(c); }, py::arg("config"),
        "The JSON text of a configuration (reads back equal; poses, written in degrees, to 1e-15).");

  m.def("read_jigsaws_kinematics", [](const std::string& path, double rate) {
    std::ifstream in = openFile(path);
    const io::JigsawsKinematics k = io::readJigsawsKinematics(in, path, rate);
    py::dict d;
    d["master_left"] = manipulator(k.master_left);
    d["master_right"] = manipulator(k.master_right);
    d["slave_left"] = manipulator(k.slave_left);
    d["slave_right"] = manipulator(k.slave_right);
    py::array_t<double> t(static_cast<py::ssize_t>(k.frames()));
    for (std::size_t i = 0; i < k.frames(); ++i) t.mutable_at(static_cast<py::ssize_t>(i)) = static_cast<double>(i) / rate;
    d["time"] = t;
    d["rate"] = rate;
    return d;
  }, py::arg("path"), py::arg("rate") = 30.0,
        "A JIGSAWS kinematics file: {'time': (n,), 'rate', 'master_left' | 'master_right' | 'slave_left' | "
        "'slave_right': {'position' (n, 3) [m], 'rotation' (n, 3, 3), 'linear_velocity' (n, 3), "
        "'angular_velocity' (n, 3), 'gripper' (n,)}}.");
  m.def("read_jigsaws_transcription", [](const std::string& path, const std::string& task) {
    std::ifstream in = openFile(path);
    std::vector<py::tuple> out;
    for (const io::JigsawsGesture& g : io::readJigsawsTranscription(in, path, task))
      out.push_back(py::make_tuple(g.start, g.end, g.label));
    return out;
  }, py::arg("path"), py::arg("task") = "",
        "A JIGSAWS transcription: [(start, end, label)], frames 1-based and inclusive; with a task "
        "('Knot_Tying') only its gestures are accepted.");
  m.def("find_jigsaws_trials", [](const std::string& dir) {
    std::vector<py::dict> out;
    for (const io::JigsawsTrialFiles& t : io::findJigsawsTrials(dir)) {
      py::dict d;
      d["name"] = t.name;
      d["subject"] = t.subject;
      d["task"] = t.task;
      d["kinematics"] = t.kinematics;
      d["transcription"] = t.transcription;
      out.push_back(d);
    }
    return out;
  }, py::arg("dir"), "The trials of a JIGSAWS task folder with kinematics and transcription, in name order.");
}

}  // namespace fulcrum::python
