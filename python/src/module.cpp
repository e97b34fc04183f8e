// The Python module fulcrum._fulcrum: statuses and exceptions here, the modules' bindings in their
// own translation units (bind_*.cpp).
#include <pybind11/pybind11.h>

#include "common.hpp"
#include "fulcrum/core/report.hpp"
#include "fulcrum/core/version.hpp"

namespace py = pybind11;
using fulcrum::Status;

PYBIND11_MODULE(_fulcrum, m) {
  m.doc() = "fulcrum: generic algorithms for robot-assisted minimally invasive surgery (C++20, Eigen)";
  m.attr("__version__") = fulcrum::versionString();

  py::enum_<Status>(m, "Status", "A loop-rate function's outcome (fulcrum::Status); OK is success.")
      .value("OK", Status::kOk)
      .value("NON_FINITE_INPUT", Status::kNonFiniteInput)
      .value("INVALID_ARGUMENT", Status::kInvalidArgument)
      .value("OUT_OF_RANGE", Status::kOutOfRange)
      .value("NOT_NORMALIZED", Status::kNotNormalized)
      .value("UNREACHABLE", Status::kUnreachable)
      .value("NO_SOLUTION_IN_LIMITS", Status::kNoSolutionInLimits)
      .value("SINGULAR", Status::kSingular)
      .value("TOO_CLOSE_TO_FULCRUM", Status::kTooCloseToFulcrum)
      .value("STEP_TOO_LARGE", Status::kStepTooLarge)
      .value("NOT_CONVERGED", Status::kNotConverged)
      .value("RANK_DEFICIENT", Status::kRankDeficient)
      .value("STALE", Status::kStale)
      .value("LINK_LOST", Status::kLinkLost)
      .value("MALFORMED", Status::kMalformed)
      .value("AUTHENTICATION_FAILED", Status::kAuthenticationFailed)
      .value("REPLAYED", Status::kReplayed)
      .value("NOT_READY", Status::kNotReady)
      .value("CAPACITY_EXCEEDED", Status::kCapacityExceeded)
      .value("THRESHOLD_REACHED", Status::kThresholdReached);
  m.def("status_text", [](Status s) { return fulcrum::core::toString(s); }, py::arg("status"),
        "The C++ library's words for a status (\"unreachable\", ...).");

  // fulcrum.StatusError(RuntimeError): a call whose C++ status is not OK; `.status` is the Status.
  // fulcrum.InvalidInput(ValueError): setup code refused its input; `.item` names the offending item.
  static py::handle status_error = PyErr_NewExceptionWithDoc(
      "fulcrum.StatusError", "A fulcrum call returned a status other than OK (its .status).", PyExc_RuntimeError,
      nullptr);
  static py::handle invalid_input = PyErr_NewExceptionWithDoc(
      "fulcrum.InvalidInput", "fulcrum refused its input; .item names the offending item.", PyExc_ValueError, nullptr);
  m.attr("StatusError") = status_error;
  m.attr("InvalidInput") = invalid_input;
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const fulcrum::python::StatusFailure& e) {
      py::object inst = py::reinterpret_borrow<py::object>(status_error)(py::str(e.what()));
      inst.attr("status") = py::cast(e.status());
      PyErr_SetObject(status_error.ptr(), inst.ptr());
    } catch (const fulcrum::InvalidInput& e) {
      py::object inst = py::reinterpret_borrow<py::object>(invalid_input)(py::str(e.what()));
      inst.attr("item") = py::str(e.item());
      PyErr_SetObject(invalid_input.ptr(), inst.ptr());
    }
  });

  py::class_<fulcrum::core::Report>(m, "Report", "An offline computation's outcome: a status and, unless OK, why.")
      .def_readonly("status", &fulcrum::core::Report::status)
      .def_readonly("reason", &fulcrum::core::Report::reason)
      .def_property_readonly("ok", &fulcrum::core::Report::ok)
      .def("__bool__", &fulcrum::core::Report::ok)
      .def("__repr__", [](const fulcrum::core::Report& r) {
        return "<fulcrum.Report " + std::string(fulcrum::core::toString(r.status)) + (r.reason.empty() ? "" : ": " + r.reason) + ">";
      });

  py::module_ kin = m.def_submodule("kinematics", "OPW arms, robot models, the trocar, arms, the four-arm gantry.");
  fulcrum::python::bindKinematics(kin);
  py::module_ io = m.def_submodule("io", "File formats: the system configuration, JIGSAWS recordings.");
  fulcrum::python::bindIo(io);
  py::module_ trajectory = m.def_submodule("trajectory", "The four tasklet motions of [Paper] eq. (3)-(6), sampled to arrays.");
  fulcrum::python::bindTrajectory(trajectory);
  py::module_ task = m.def_submodule("task", "The task algebra of [Paper] 3.1: task files, validation, schedules, conflicts.");
  fulcrum::python::bindTask(task);
  py::module_ skill = m.def_submodule("skill", "Learning by demonstration: events, gesture segmentation, boundary scoring, "
                                               "the task automaton, the knowledge base.");
  fulcrum::python::bindSkill(skill);
  fulcrum::python::bindSkillKnowledge(skill);
  py::module_ vision = m.def_submodule("vision", "Cameras, stereo triangulation, interaction matrices, the control laws.");
  fulcrum::python::bindVision(vision);
  py::module_ haptics = m.def_submodule("haptics", "The incision force model of eq. (23) and its identification.");
  fulcrum::python::bindHaptics(haptics);
#ifdef FULCRUM_PYTHON_FEM
  py::module_ fem = m.def_submodule("fem", "Tetrahedral meshes, the cuttable XFEM body (CHOLMOD), VTU output.");
  fulcrum::python::bindFem(fem);
#endif
}
