// fulcrum.skill, first part: the events of a recording, the gesture segmenters (the paper's events and
// the learned boundary scorer), boundary scoring and leave-one-subject-out evaluation. The task
// automaton and the knowledge base are in bind_skill_knowledge.cpp (two translation units build in
// parallel).
#include <filesystem>
#include <string>
#include <vector>

#include <pybind11/stl.h>

#include "common.hpp"
#include "fulcrum/skill/boundary_scorer.hpp"
#include "fulcrum/skill/events.hpp"
#include "fulcrum/skill/gestures.hpp"

namespace fulcrum::python {
namespace {

using namespace skill;  // NOLINT(google-build-using-namespace): binding TU

py::array_t<double> times(const std::vector<GestureBoundary>& b) {
  py::array_t<double> a(static_cast<py::ssize_t>(b.size()));
  for (std::size_t i = 0; i < b.size(); ++i) a.mutable_at(static_cast<py::ssize_t>(i)) = b[i].time;
  return a;
}

void checkTrials(const std::vector<LabelledTrial>& trials) {
  for (const LabelledTrial& t : trials)
    if (t.demo.arms.size() != 2) throw InvalidInput("trial '" + t.name + "'", "needs a two-arm demonstration");
}

}  // namespace

void bindSkill(py::module_& m) {
  // Events.
  py::class_<DwellOptions>(m, "DwellOptions", "A dwell: every sample of a window within radius of its first.")
      .def(py::init<>())
      .def_readwrite("radius", &DwellOptions::radius, "[m]")
      .def_readwrite("duration", &DwellOptions::duration, "the window's length [s]")
      .def_readwrite("smoothing", &DwellOptions::smoothing, "moving-average window before the test [s]");
  py::class_<EventOptions>(m, "EventOptions", "Dwell, gripper and force thresholds of the events.")
      .def(py::init<>())
      .def_readwrite("dwell", &EventOptions::dwell)
      .def_readwrite("jaw_close", &EventOptions::jaw_close, "[rad]")
      .def_readwrite("jaw_open", &EventOptions::jaw_open, "[rad] (> jaw_close)")
      .def_readwrite("force_on", &EventOptions::force_on, "[N]")
      .def_readwrite("force_off", &EventOptions::force_off, "[N] (< force_on)");
  py::enum_<EventKind>(m, "EventKind", "What happened at a sample.")
      .value("DWELL_START", EventKind::kDwellStart)
      .value("DWELL_END", EventKind::kDwellEnd)
      .value("GRIPPER_CLOSE", EventKind::kGripperClose)
      .value("GRIPPER_OPEN", EventKind::kGripperOpen)
      .value("FORCE_ON", EventKind::kForceOn)
      .value("FORCE_OFF", EventKind::kForceOff);
  py::class_<Event>(m, "Event", "One event of a recording.")
      .def_readonly("kind", &Event::kind)
      .def_readonly("sample", &Event::sample, "sample index (0-based)")
      .def_readonly("time", &Event::time, "[s]")
      .def("__repr__", [](const Event& e) {
        return "<fulcrum.skill.Event " + std::to_string(static_cast<int>(e.kind)) + " at " + std::to_string(e.time) + " s>";
      });
  m.def("detect_dwells", [](const py::handle& time, const py::handle& position, const DwellOptions& o) {
    const std::vector<double> t = doubles(time, "time");
    const std::vector<Eigen::Vector3d> x = vectors3(position, "position");
    std::vector<std::pair<std::size_t, std::size_t>> out;
    for (const SampleRange& r : detectDwells(t, x, o)) out.emplace_back(r.begin, r.end);
    return out;
  }, py::arg("time"), py::arg("position"), py::arg("options") = DwellOptions{},
        "The dwells of a path: [(begin, end)] sample ranges (end one past the last).");
  m.def("detect_events", &detectEvents, py::arg("arm"), py::arg("options") = EventOptions{},
        "Every event of one arm (dwells, gripper, force), sorted by sample.");

  // Gesture boundaries.
  py::class_<GestureOptions>(m, "GestureOptions", "The paper's event segmenter (gripper events and motion onsets).")
      .def(py::init<>())
      .def_readwrite("use_gripper", &GestureOptions::use_gripper)
      .def_readwrite("use_dwells", &GestureOptions::use_dwells)
      .def_readwrite("dwell", &GestureOptions::dwell)
      .def_readwrite("close_fraction", &GestureOptions::close_fraction)
      .def_readwrite("open_fraction", &GestureOptions::open_fraction)
      .def_readwrite("merge", &GestureOptions::merge, "[s]")
      .def_readwrite("min_gesture", &GestureOptions::min_gesture, "[s]");
  py::class_<GestureBoundary>(m, "GestureBoundary", "A detected boundary between gestures.")
      .def_readonly("sample", &GestureBoundary::sample, "0-based (JIGSAWS frame = sample + 1)")
      .def_readonly("time", &GestureBoundary::time, "[s]")
      .def_readonly("gripper", &GestureBoundary::gripper, "a gripper event (else a motion onset)");
  m.def("segment_gestures", &segmentGestures, py::arg("demo"), py::arg("options") = GestureOptions{},
        "Gesture boundaries from the paper's events.");
  m.def("boundary_times", &times, py::arg("boundaries"), "(n,) times [s] of a list of GestureBoundary.");
  m.def("gripper_baseline", [](const io::Demonstration& d) { return array(gripperBaseline(d)); }, py::arg("demo"),
        "(n,) boundary times [s] of the gripper-events-only baseline.");

  py::class_<BoundaryScore>(m, "BoundaryScore", "Precision, recall and F1 of detected against true boundaries.")
      .def_readonly("precision", &BoundaryScore::precision)
      .def_readonly("recall", &BoundaryScore::recall)
      .def_readonly("f1", &BoundaryScore::f1)
      .def_property_readonly("offsets", [](const BoundaryScore& s) { return array(s.offsets); },
                             "detected - true time of each match [s]");
  m.def("score_boundaries", [](const py::handle& detected, const py::handle& truth, double tolerance) {
    return scoreBoundaries(doubles(detected, "detected"), doubles(truth, "truth"), tolerance);
  }, py::arg("detected"), py::arg("truth"), py::arg("tolerance"),
        "One-to-one matching within +-tolerance [s] (a maximum matching).");
  py::class_<BoundaryCounts>(m, "BoundaryCounts", "Counts of a boundary evaluation (add them to micro-average).")
      .def(py::init<>())
      .def_readwrite("matched", &BoundaryCounts::matched)
      .def_readwrite("detected", &BoundaryCounts::detected)
      .def_readwrite("truth", &BoundaryCounts::truth)
      .def("score", &BoundaryCounts::score)
      .def("__iadd__", &BoundaryCounts::operator+=, py::arg("other"));
  m.def("count_boundaries", [](const py::handle& detected, const py::handle& truth, double tolerance) {
    return countBoundaries(doubles(detected, "detected"), doubles(truth, "truth"), tolerance);
  }, py::arg("detected"), py::arg("truth"), py::arg("tolerance"));

  // The learned boundary scorer.
  m.attr("BOUNDARY_FEATURE_COUNT") = kBoundaryFeatureCount;
  m.def("boundary_features", [](const io::Demonstration& d) {
    return array2(boundaryFeatures(d));
  }, py::arg("demo"), "(n, BOUNDARY_FEATURE_COUNT) features of a two-arm recording.");
  py::class_<BoundaryScorer>(m, "BoundaryScorer", "A logistic boundary scorer and its peak picking.")
      .def_property_readonly("mean", [](const BoundaryScorer& s) { return array(s.mean); })
      .def_property_readonly("scale", [](const BoundaryScorer& s) { return array(s.scale); })
      .def_property_readonly("weights", [](const BoundaryScorer& s) { return array(s.weights); })
      .def_readonly("bias", &BoundaryScorer::bias)
      .def_readwrite("threshold", &BoundaryScorer::threshold)
      .def_readwrite("min_separation", &BoundaryScorer::min_separation, "[s]")
      .def_readwrite("drop_first", &BoundaryScorer::drop_first)
      .def_readwrite("drop_last", &BoundaryScorer::drop_last)
      .def_readonly("trained_on", &BoundaryScorer::trained_on)
      .def("probability", [](const BoundaryScorer& s, const py::handle& features) {
        const Array f = Array::ensure(features);
        const auto m = static_cast<py::ssize_t>(kBoundaryFeatureCount);
        if (!f || f.ndim() != 2 || f.shape(1) != m || s.weights.size() != m)
          throw py::value_error("features: expected an (n, " + std::to_string(m) + ") array");
        const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> F(
            f.data(), f.shape(0), f.shape(1));
        return array(s.probability(F));
      }, py::arg("features"), "(n,) boundary probability of every sample.");
  m.def("load_boundary_scorer", &loadBoundaryScorer, py::arg("path"),
        "A scorer parameter file (data/skill/jigsaws_boundary_scorer.json is the shipped one).");
  m.def("parse_boundary_scorer", &parseBoundaryScorer, py::arg("text"), py::arg("name") = "<string>");
  m.def("boundary_scorer_json", [](const BoundaryScorer& s) { return toJson(s).dump(2); }, py::arg("scorer"));
  m.def("segment_with_scorer", &segmentWithScorer, py::arg("demo"), py::arg("scorer"),
        "Gesture boundaries of a two-arm recording from the learned scorer.");

  py::class_<LabelledTrial>(m, "LabelledTrial", "One labelled recording for training and evaluation.")
      .def(py::init([](std::string name, std::string subject, io::Demonstration demo, const py::handle& boundaries) {
        return LabelledTrial{std::move(name), std::move(subject), std::move(demo), doubles(boundaries, "boundaries")};
      }), py::arg("name"), py::arg("subject"), py::arg("demo"), py::arg("boundaries"))
      .def_readonly("name", &LabelledTrial::name)
      .def_readonly("subject", &LabelledTrial::subject)
      .def_readonly("demo", &LabelledTrial::demo)
      .def_property_readonly("boundaries", [](const LabelledTrial& t) { return array(t.boundaries); }, "true times [s]");
  m.def("load_jigsaws_trial", [](const std::string& kinematics, const std::string& transcription, double rate) {
    const std::string stem = std::filesystem::path(kinematics).stem().string();
    const io::JigsawsTrialFiles f{stem, io::jigsawsSubjectOf(stem), io::jigsawsTaskOf(stem), kinematics, transcription};
    return loadJigsawsTrial(f, rate);
  }, py::arg("kinematics"), py::arg("transcription"), py::arg("rate") = 30.0,
        "A JIGSAWS trial: both slave arms and the true boundaries (starts of every gesture but the first).");
  m.def("load_jigsaws_trials", &loadJigsawsTrials, py::arg("dir"), py::arg("rate") = 30.0,
        "Every labelled trial of a JIGSAWS task folder.");
  py::class_<BoundaryTrainingOptions>(m, "BoundaryTrainingOptions", "Settings of train_boundary_scorer.")
      .def(py::init<>())
      .def_readwrite("label_halfwidth", &BoundaryTrainingOptions::label_halfwidth, "[s]")
      .def_readwrite("l2", &BoundaryTrainingOptions::l2)
      .def_readwrite("max_iterations", &BoundaryTrainingOptions::max_iterations)
      .def_readwrite("selection_tolerance", &BoundaryTrainingOptions::selection_tolerance, "[s]")
      .def_readwrite("separations", &BoundaryTrainingOptions::separations, "[s]")
      .def_readwrite("threshold_steps", &BoundaryTrainingOptions::threshold_steps);
  m.def("train_boundary_scorer", [](const std::vector<LabelledTrial>& trials, const BoundaryTrainingOptions& o) {
    checkTrials(trials);
    py::gil_scoped_release unlocked;
    return trainBoundaryScorer(trials, o);
  }, py::arg("trials"), py::arg("options") = BoundaryTrainingOptions{}, "A scorer trained on labelled trials (deterministic).");
  py::class_<LosoResult::Fold>(m, "LosoFold", "One held-out subject of evaluate_loso.")
      .def_readonly("subject", &LosoResult::Fold::subject)
      .def_readonly("threshold", &LosoResult::Fold::threshold)
      .def_readonly("min_separation", &LosoResult::Fold::min_separation)
      .def_readonly("at_half", &LosoResult::Fold::at_half, "counts at +-0.5 s")
      .def_readonly("at_one", &LosoResult::Fold::at_one, "counts at +-1 s")
      .def_readonly("gripper_half", &LosoResult::Fold::gripper_half)
      .def_readonly("gripper_one", &LosoResult::Fold::gripper_one);
  py::class_<LosoResult>(m, "LosoResult", "Leave-one-subject-out folds; pooled(0..3) micro-averages them.")
      .def_readonly("folds", &LosoResult::folds)
      .def("pooled", [](const LosoResult& r, int which) {
        if (which < 0 || which > 3) throw py::value_error("which: 0 (ours, 0.5 s), 1 (ours, 1 s), 2, 3 (gripper only)");
        return r.pooled(which);
      }, py::arg("which"));
  m.def("evaluate_loso", [](const std::vector<LabelledTrial>& trials, const BoundaryTrainingOptions& o) {
    checkTrials(trials);
    py::gil_scoped_release unlocked;
    return evaluateLoso(trials, o);
  }, py::arg("trials"), py::arg("options") = BoundaryTrainingOptions{},
        "For each subject, a scorer trained on the others segments its trials.");
}

}  // namespace fulcrum::python
