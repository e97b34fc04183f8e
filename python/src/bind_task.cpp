// fulcrum.task: the task algebra of [Paper] §3.1 — tasks from files, their validation (eq. 1–2),
// minimum-makespan schedules, minimal conflict sets and the execution order.
#include <string>
#include <vector>

#include <pybind11/stl.h>

#include "common.hpp"
#include "fulcrum/task.hpp"

namespace fulcrum::python {

namespace {

// Relations built field by field in Python may name tasklets that do not exist; `Task::validate`
// reports them, but the planner and `allRelations` index them unchecked.
void checkRelation(const task::Relation& r, std::size_t tasklets, const std::string& item) {
  const auto n = static_cast<int>(tasklets);
  if (r.a < 0 || r.a >= n || r.b < 0 || r.b >= n)
    throw InvalidInput(item, "names tasklet " + std::to_string(r.a < 0 || r.a >= n ? r.a : r.b) + " of " +
                                 std::to_string(n));
}

}  // namespace

void checkRelationIndices(const task::Task& t) {
  for (std::size_t k = 0; k < t.relations.size(); ++k)
    checkRelation(t.relations[k], t.tasklets.size(), "relations[" + std::to_string(k) + "]");
}

void bindTask(py::module_& m) {
  using namespace task;  // NOLINT(google-build-using-namespace): binding TU

  py::enum_<TaskletKind>(m, "TaskletKind", "The four tasklet kinds of eq. (3)-(6).")
      .value("LINEAR", TaskletKind::kLinear)
      .value("PLANAR", TaskletKind::kPlanar)
      .value("FORCE_RESTRICTED", TaskletKind::kForceRestricted)
      .value("SYNCHRONIZED", TaskletKind::kSynchronized);
  py::enum_<RelationType>(m, "RelationType", "The relations of eq. (2): a < b, a = b, a != b.")
      .value("PRECEDES", RelationType::kPrecedes)
      .value("SYNCHRONOUS", RelationType::kSynchronous)
      .value("EXCLUDES", RelationType::kExcludes);

  py::class_<Tasklet>(m, "Tasklet", "A tasklet: a transition carried out by one manipulator (its track).")
      .def(py::init<>())
      .def_readwrite("name", &Tasklet::name)
      .def_readwrite("kind", &Tasklet::kind)
      .def_readwrite("track", &Tasklet::track, "the manipulator ('left', 'right', 'assist')")
      .def_readwrite("min_duration", &Tasklet::min_duration, "[s], > 0")
      .def_readwrite("max_duration", &Tasklet::max_duration, "[s], >= min_duration (may be inf)")
      .def_readwrite("pre", &Tasklet::pre, "pre-condition: {'object.property': bool | float | str}")
      .def_readwrite("post", &Tasklet::post, "post-condition (the facts it establishes)")
      .def_readwrite("reference", &Tasklet::reference, "SYNCHRONIZED: the tasklet it follows (eq. 6)")
      .def("__repr__", [](const Tasklet& t) {
        return "<fulcrum.task.Tasklet '" + t.name + "' " + toString(t.kind) + " on '" + t.track + "'>";
      });
  py::class_<Relation>(m, "Relation", "One relation between two tasklets (by index).")
      .def(py::init<>())
      .def_readwrite("type", &Relation::type)
      .def_readwrite("a", &Relation::a)
      .def_readwrite("b", &Relation::b)
      .def_readwrite("implicit", &Relation::implicit, "added by the task (same-track exclusion), not written");
  py::class_<Violation>(m, "Violation", "A problem found by Task.validate().")
      .def_readonly("what", &Violation::what)
      .def_readonly("names", &Violation::names, "the tasklets or facts involved")
      .def("__repr__", [](const Violation& v) { return "<fulcrum.task.Violation " + v.what + ">"; });

  py::class_<Task>(m, "Task", "A task {tasklets, <, =, !=} with the environment it starts from and must reach.")
      .def(py::init<>())
      .def_readwrite("name", &Task::name)
      .def_readwrite("pre", &Task::pre, "the initial facts")
      .def_readwrite("post", &Task::post, "the facts the task must establish")
      .def_readwrite("tasklets", &Task::tasklets, "a copy on reading; assign a list (or use add_tasklet)")
      .def_readwrite("relations", &Task::relations, "the relations as written")
      .def("add_tasklet", [](Task& t, const Tasklet& x) { t.tasklets.push_back(x); }, py::arg("tasklet"))
      .def("find", &Task::find, py::arg("name"), "Index of a tasklet by name, or -1.")
      .def("relate", &Task::relate, py::arg("a"), py::arg("type"), py::arg("b"),
           "Adds a relation by names; InvalidInput for an unknown tasklet.")
      .def("all_relations", [](const Task& t) { checkRelationIndices(t); return t.allRelations(); }, "The written relations and the implicit same-track exclusions.")
      .def("describe", [](const Task& t, const Relation& r) {
        checkRelation(r, t.tasklets.size(), "relation");
        return t.describe(r);
      }, py::arg("relation"), "A relation as text ('a < b').")
      .def("validate", &Task::validate, "Every violation of eq. (1) and the relations' rules (empty: valid).");

  m.def("parse_task", [](const std::string& text, const std::string& source) { return parseTask(text, source); },
        py::arg("text"), py::arg("source") = "<string>", "A task from JSON text; InvalidInput names source:line:column.");
  m.def("load_task", &loadTask, py::arg("path"), "A task from a task file (*.task.json).");
  m.def("task_json", [](const Task& t) { return toJson(t); }, py::arg("task"), "The task file text of a task.");

  py::class_<PlanOptions>(m, "PlanOptions", "Budgets of the branch and bound.")
      .def(py::init<>())
      .def_readwrite("max_nodes", &PlanOptions::max_nodes, "nodes over all searches of one call")
      .def_readwrite("max_seconds", &PlanOptions::max_seconds, "wall time of one call [s]");
  py::class_<Slot>(m, "Slot", "Start and end of one tasklet in a schedule [s].")
      .def_readonly("start", &Slot::start)
      .def_readonly("end", &Slot::end)
      .def_readonly("latest_start", &Slot::latest_start)
      .def_property_readonly("slack", &Slot::slack);
  py::class_<Conflict>(m, "Conflict", "A minimal set of relations (and duration bounds) that cannot hold together.")
      .def_readonly("relations", &Conflict::relations, "indices into Task.all_relations()")
      .def_readonly("described", &Conflict::described, "the same relations as text")
      .def_readonly("bounds", &Conflict::bounds, "tasklets whose duration bounds take part");
  py::class_<PlanResult>(m, "PlanResult", "A schedule, or why there is none.")
      .def_readonly("consistent", &PlanResult::consistent)
      .def_readonly("slots", &PlanResult::slots, "per tasklet, in the task's order")
      .def_readonly("makespan", &PlanResult::makespan, "[s]")
      .def_readonly("conflict", &PlanResult::conflict)
      .def_readonly("nodes", &PlanResult::nodes)
      .def_readonly("budget_exhausted", &PlanResult::budget_exhausted)
      .def_property_readonly("starts", [](const PlanResult& r) {
        py::array_t<double> a(static_cast<py::ssize_t>(r.slots.size()));
        for (std::size_t i = 0; i < r.slots.size(); ++i) a.mutable_at(static_cast<py::ssize_t>(i)) = r.slots[i].start;
        return a;
      }, "(n,) start times [s]")
      .def_property_readonly("ends", [](const PlanResult& r) {
        py::array_t<double> a(static_cast<py::ssize_t>(r.slots.size()));
        for (std::size_t i = 0; i < r.slots.size(); ++i) a.mutable_at(static_cast<py::ssize_t>(i)) = r.slots[i].end;
        return a;
      }, "(n,) end times [s]");
  m.def("plan", [](const Task& t, const PlanOptions& o) {
    checkRelationIndices(t);
    return plan(t, o);
  }, py::arg("task"),
        py::arg("options") = PlanOptions{}, "Minimum-makespan schedule, or a minimal conflict (branch and bound).");
  m.def("plan_first_feasible", [](const Task& t, const PlanOptions& o) {
    checkRelationIndices(t);
    return planFirstFeasible(t, o);
  },
        py::arg("task"), py::arg("options") = PlanOptions{}, "The first consistent schedule found.");
  py::class_<SyncPoint>(m, "SyncPoint", "Tasklets that start together.")
      .def_readonly("time", &SyncPoint::time)
      .def_readonly("tasklets", &SyncPoint::tasklets);
  py::class_<ExecutionOrder>(m, "ExecutionOrder", "Per-track sequences, synchronisation points, cross-track waits.")
      .def_readonly("tracks", &ExecutionOrder::tracks)
      .def_readonly("sequences", &ExecutionOrder::sequences)
      .def_readonly("sync_points", &ExecutionOrder::sync_points)
      .def_readonly("waits", &ExecutionOrder::waits, "(b, a): b waits for a");
  m.def("execution_order", [](const Task& t, const PlanResult& p) {
    checkRelationIndices(t);
    if (p.consistent && p.slots.size() != t.tasklets.size())
      throw InvalidInput("plan", "has " + std::to_string(p.slots.size()) + " slots for " +
                                     std::to_string(t.tasklets.size()) + " tasklets (a plan of another task)");
    return executionOrder(t, p);
  }, py::arg("task"), py::arg("plan"),
        "What a runtime needs from a consistent schedule.");
}

}  // namespace fulcrum::python
