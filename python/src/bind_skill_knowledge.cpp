// fulcrum.skill, second part: the task automaton that segments a demonstration into its task's
// tasklets, learning a knowledge base from one demonstration, and the knowledge base file.
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/stl.h>

#include "common.hpp"
#include "fulcrum/skill/knowledge_base.hpp"
#include "fulcrum/skill/segmenter.hpp"

namespace fulcrum::python {

void bindSkillKnowledge(py::module_& m) {
  using namespace skill;  // NOLINT(google-build-using-namespace): binding TU

  py::class_<SegmenterOptions>(m, "SegmenterOptions", "Thresholds of the task automaton.")
      .def(py::init<>())
      .def_readwrite("events", &SegmenterOptions::events)
      .def_readwrite("min_travel", &SegmenterOptions::min_travel, "[m]")
      .def_readwrite("relation_slack", &SegmenterOptions::relation_slack, "[s]");
  py::class_<Segment>(m, "Segment", "A recognised tasklet of a demonstration.")
      .def_readonly("tasklet", &Segment::tasklet)
      .def_readonly("kind", &Segment::kind)
      .def_readonly("track", &Segment::track)
      .def_property_readonly("range", [](const Segment& s) { return std::make_pair(s.range.begin, s.range.end); })
      .def_readonly("start_time", &Segment::start_time)
      .def_readonly("end_time", &Segment::end_time)
      .def_readonly("gripper_closed", &Segment::gripper_closed);
  py::class_<SegmentationResult>(m, "SegmentationResult", "The automaton's verdict: the segments, or why not.")
      .def_readonly("report", &SegmentationResult::report)
      .def_readonly("failed_tasklet", &SegmentationResult::failed_tasklet)
      .def_readonly("failed_track", &SegmentationResult::failed_track)
      .def_readonly("failed_time", &SegmentationResult::failed_time)
      .def_readonly("segments", &SegmentationResult::segments)
      .def_readonly("tracks", &SegmentationResult::tracks)
      .def_readonly("events", &SegmentationResult::events);
  // TaskAutomaton validates the task first (relations naming missing tasklets included).
  m.def("segment_task", [](const task::Task& t, const io::Demonstration& d, const SegmenterOptions& o) {
    return TaskAutomaton(t).run(d, o);
  }, py::arg("task"), py::arg("demo"), py::arg("options") = SegmenterOptions{},
        "Runs the task's automaton over a demonstration (one arm per track).");

  py::class_<Environment>(m, "Environment", "Named object poses (4x4, world <- object) and spherical obstacles.")
      .def(py::init<>())
      .def_property("objects", [](const Environment& e) {
        py::dict d;
        for (const auto& [k, T] : e.objects) d[py::str(k)] = array(T);
        return d;
      }, [](Environment& e, const py::dict& d) {
        std::map<std::string, Eigen::Isometry3d> o;
        for (const auto& [k, v] : d) o[py::cast<std::string>(k)] = pose(v, "objects[...]");
        e.objects = std::move(o);
      }, "{name: (4, 4)}")
      .def("add_obstacle", [](Environment& e, const py::handle& centre, double radius) {
        e.obstacles.push_back({vec<3>(centre, "centre"), radius});
      }, py::arg("centre"), py::arg("radius"))
      .def_property_readonly("obstacles", [](const Environment& e) {
        std::vector<std::pair<py::array_t<double>, double>> o;
        for (const Environment::Sphere& s : e.obstacles) o.emplace_back(array(s.centre), s.radius);
        return o;
      }, "[(centre (3,), radius)]");
  py::class_<GeneralKnowledge>(m, "GeneralKnowledge", "How every tasklet kind is executed.")
      .def(py::init<>())
      .def_readwrite("force_factor", &GeneralKnowledge::force_factor)
      .def_readwrite("min_force_threshold", &GeneralKnowledge::min_force_threshold, "[N]")
      .def_readwrite("rate", &GeneralKnowledge::rate, "[Hz]")
      .def_readwrite("blend", &GeneralKnowledge::blend, "[s]")
      .def_readwrite("hold", &GeneralKnowledge::hold, "[s]");
  py::class_<Primitive>(m, "Primitive", "An extracted primitive (in a knowledge base: the anchor's coordinates).")
      .def_readonly("tasklet", &Primitive::tasklet)
      .def_readonly("track", &Primitive::track)
      .def_readonly("kind", &Primitive::kind)
      .def_readonly("duration", &Primitive::duration, "[s]")
      .def_readonly("gripper_closed", &Primitive::gripper_closed)
      .def_property_readonly("start", [](const Primitive& p) { return array(p.start); }, "(4, 4)")
      .def_property_readonly("end", [](const Primitive& p) { return array(p.end); }, "(4, 4)")
      .def_property_readonly("waypoints", [](const Primitive& p) { return rows3(p.waypoints); }, "(k, 3) [m] (2D)")
      .def_property_readonly("max_force", [](const Primitive& p) { return array(p.max_force); }, "(3,) [N]")
      .def_readonly("reference", &Primitive::reference)
      .def_readonly("fit_rms", &Primitive::fit_rms, "[m]");
  py::class_<KnowledgeBase>(m, "KnowledgeBase", "What was learnt: the task, the executors' settings, the primitives.")
      .def_readwrite("general", &KnowledgeBase::general)
      .def_readonly("task", &KnowledgeBase::task)
      .def_readonly("anchor", &KnowledgeBase::anchor)
      .def_readonly("primitives", &KnowledgeBase::primitives);
  py::class_<LearnResult>(m, "LearnResult", "learn()'s result: report, segmentation, knowledge (when ok).")
      .def_readonly("report", &LearnResult::report)
      .def_readonly("segmentation", &LearnResult::segmentation)
      .def_readonly("knowledge", &LearnResult::knowledge);
  m.def("learn", [](const task::Task& t, const io::Demonstration& d, const Environment& e, const std::string& anchor,
                    const SegmenterOptions& o, const GeneralKnowledge& g) {
    return learn(t, d, e, anchor, o, ExtractionOptions{}, g);
  }, py::arg("task"), py::arg("demo"), py::arg("environment"), py::arg("anchor") = "site",
        py::arg("segmenter") = SegmenterOptions{}, py::arg("general") = GeneralKnowledge{},
        "Learns a task from one demonstration (a refusal is reported, not raised).");
  m.def("parse_knowledge_base", &parseKnowledgeBase, py::arg("text"), py::arg("source") = "<string>");
  m.def("load_knowledge_base", &loadKnowledgeBase, py::arg("path"));
  m.def("save_knowledge_base", &saveKnowledgeBase, py::arg("kb"), py::arg("path"));
  m.def("knowledge_base_json", [](const KnowledgeBase& kb) { return toJson(kb); }, py::arg("kb"),
        "The knowledge base file's text (reads back exactly).");
}

}  // namespace fulcrum::python
