// fulcrum.io: the system configuration file and the JIGSAWS recordings, read into NumPy arrays.
#include <fstream>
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

py::array_t<double> rows3(const std::vector<Eigen::Vector3d>& v) {
  py::array_t<double> a({static_cast<py::ssize_t>(v.size()), py::ssize_t(3)});
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int j = 0; j < 3; ++j) a.mutable_at(static_cast<py::ssize_t>(i), j) = v[i](j);
  return a;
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

}  // namespace

void bindIo(py::module_& m) {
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
