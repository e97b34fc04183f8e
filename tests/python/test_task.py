"""fulcrum.task: task files, validation, schedules and conflicts — the same answers as fulcrum-plan."""
import csv
import subprocess

import numpy as np
import pytest

import fulcrum
from fulcrum import task
from conftest import example


def knot_tying(source_dir):
    return task.load_task(str(source_dir / "examples/knot_tying/knot_tying.task.json"))


def test_load_validate_plan_and_the_cpp_schedule(source_dir, build_dir, tmp_path):
    t = knot_tying(source_dir)
    assert t.validate() == []
    p = task.plan(t)
    assert p.consistent and not p.budget_exhausted
    subprocess.run([str(example(build_dir, "fulcrum-plan")), str(source_dir / "examples/knot_tying/knot_tying.task.json"),
                    "--out", str(tmp_path)], check=True, capture_output=True)
    with open(tmp_path / "schedule.csv") as f:
        rows = list(csv.DictReader(f))
    assert [r["tasklet"] for r in rows] == [x.name for x in t.tasklets]
    for r, s in zip(rows, p.slots):  # the CSV holds 6 significant digits
        assert np.isclose(float(r["start"]), s.start, rtol=1e-5, atol=1e-9)
        assert np.isclose(float(r["end"]), s.end, rtol=1e-5, atol=1e-9)
        assert np.isclose(float(r["latest_start"]), s.latest_start, rtol=1e-5, atol=1e-9)
    assert p.makespan == max(s.end for s in p.slots)
    assert np.array_equal(p.starts, [s.start for s in p.slots])


def test_schedule_respects_every_relation(source_dir):
    t = knot_tying(source_dir)
    p = task.plan(t)
    for r in t.all_relations():
        a, b = p.slots[r.a], p.slots[r.b]
        if r.type == task.RelationType.PRECEDES:
            assert a.end <= b.start + 1e-9
        elif r.type == task.RelationType.SYNCHRONOUS:
            assert abs(a.start - b.start) < 1e-9
        else:
            assert a.end <= b.start + 1e-9 or b.end <= a.start + 1e-9
    eo = task.execution_order(t, p)
    assert sorted(sum(eo.sequences, [])) == sorted(x.name for x in t.tasklets)


def test_round_trip_through_the_file_format(source_dir):
    t = knot_tying(source_dir)
    back = task.parse_task(task.task_json(t), "back.json")
    assert task.task_json(back) == task.task_json(t)
    assert [x.pre for x in back.tasklets] == [x.pre for x in t.tasklets]


def build_contradiction():
    t = task.Task()
    t.name = "loop"
    for name in ("a", "b"):
        x = task.Tasklet()
        x.name, x.track, x.min_duration, x.max_duration = name, name, 1.0, 1.0
        t.add_tasklet(x)
    t.relate("a", task.RelationType.PRECEDES, "b")
    t.relate("b", task.RelationType.PRECEDES, "a")
    return t


def test_contradictory_task_gives_a_minimal_conflict():
    p = task.plan(build_contradiction())
    assert not p.consistent
    assert sorted(p.conflict.described) == ["a < b", "b < a"]
    assert task.execution_order(build_contradiction(), p).tracks == []


def test_bad_input():
    t = build_contradiction()
    with pytest.raises(fulcrum.InvalidInput) as e:
        t.relate("a", task.RelationType.PRECEDES, "nobody")
    assert "nobody" in str(e.value)
    r = task.Relation()
    r.a, r.b = 0, 7  # built by hand: no such tasklet
    t.relations = t.relations + [r]
    assert [v.what for v in t.validate()] == ["relation 2 names tasklet 7 of 2"]  # reported, not indexed
    for call in (lambda: task.plan(t), t.all_relations):
        with pytest.raises(fulcrum.InvalidInput) as e:
            call()
        assert e.value.item == "relations[2]"
    with pytest.raises(fulcrum.InvalidInput) as e:
        task.parse_task('{"format": "fulcrum-task", "tasklets": 3}', "t.json")
    assert str(e.value).startswith("t.json:1:")
    with pytest.raises(fulcrum.InvalidInput):
        task.load_task("/nonexistent/x.task.json")


def test_the_rest_of_the_task_bindings(source_dir):
    t = knot_tying(source_dir)
    assert t.find(t.tasklets[2].name) == 2 and t.find("nobody") == -1
    rel = t.all_relations()
    assert len(rel) > len(t.relations) and any(r.implicit for r in rel)
    assert t.describe(t.relations[0]).count(" ") >= 2
    first = task.plan_first_feasible(t)
    assert first.consistent and first.makespan >= task.plan(t).makespan
    o = task.PlanOptions()
    o.max_nodes, o.max_seconds = 1, 10.0
    budget = task.plan(t, o)
    assert budget.budget_exhausted
    eo = task.execution_order(t, task.plan(t))
    assert eo.sync_points and all(len(s.tasklets) >= 2 for s in eo.sync_points) and eo.waits
    assert all(p.slack >= -1e-12 for p in task.plan(t).slots)
    broken = task.parse_task(task.task_json(t))
    x = broken.tasklets
    x[0].min_duration = -1.0
    broken.tasklets = x
    violations = broken.validate()
    assert violations and x[0].name in violations[0].names and "duration" in violations[0].what
    assert task.TaskletKind.SYNCHRONIZED in {y.kind for y in t.tasklets}
