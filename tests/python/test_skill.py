"""fulcrum.skill: events, the gesture segmenters, boundary scoring, LOSO and the knowledge base —
the same answers as the C++ programs fulcrum-segment and fulcrum-knot-tying."""
import json
import pathlib
import subprocess

import numpy as np
import pytest

import fulcrum
from fulcrum import io, skill, task
from conftest import SOURCE_DIR, example

JIGSAWS = SOURCE_DIR.parent / "shared" / "data" / "jigsaws" / "Knot_Tying"
SCORER = SOURCE_DIR / "data" / "skill" / "jigsaws_boundary_scorer.json"


def run_json(args):
    return json.loads(subprocess.run([str(a) for a in args], check=True, capture_output=True, text=True).stdout)


@pytest.fixture(scope="module")
def synthetic(build_dir, tmp_path_factory):
    d = tmp_path_factory.mktemp("synthetic")
    subprocess.run([str(example(build_dir, "fulcrum-segment")), "--write-synthetic", str(d)], check=True,
                   capture_output=True)
    return d / "Synthetic_S001.txt", d / "Synthetic_S001.transcription.txt"


def frames(boundaries):
    return [b.sample + 1 for b in boundaries]


def test_event_segmenter_matches_fulcrum_segment(build_dir, synthetic):
    kin, tr = synthetic
    cpp = run_json([example(build_dir, "fulcrum-segment"), kin, tr, "--events"])
    demo = io.read_jigsaws_demonstration(str(kin))
    ours = skill.segment_gestures(demo)
    assert frames(ours) == cpp["boundaries"] and len(ours) > 0
    trial = skill.load_jigsaws_trial(str(kin), str(tr))
    assert trial.subject == "S" and len(trial.demo.arms) == 2
    s = skill.score_boundaries(skill.boundary_times(ours), trial.boundaries, 1.0)
    assert s.f1 == cpp["score"]["1.0"]["f1"] and s.precision == cpp["score"]["1.0"]["precision"]
    base = skill.score_boundaries(skill.gripper_baseline(demo), trial.boundaries, 0.5)
    assert base.f1 == cpp["gripper_only"]["0.5"]["f1"]


def test_scorer_on_real_jigsaws_and_loso_match_fulcrum_segment(build_dir, tmp_path):
    if not JIGSAWS.is_dir():
        pytest.skip(f"no real JIGSAWS recordings at {JIGSAWS} (they live beside the project, in ../shared)")
    seg = example(build_dir, "fulcrum-segment")
    trials = skill.load_jigsaws_trials(str(JIGSAWS))
    assert len(trials) >= 4 and len({t.subject for t in trials}) >= 2
    scorer = skill.load_boundary_scorer(str(SCORER))
    shipped = run_json([seg, "--jigsaws", JIGSAWS])
    by_name = {t["name"]: t for t in shipped["trials"]}
    for t in trials:
        ours = skill.segment_with_scorer(t.demo, scorer)
        assert frames(ours) == by_name[t.name]["boundaries"], t.name
        p = scorer.probability(skill.boundary_features(t.demo))
        assert p.shape == (len(t.demo.arms[0]),) and np.all((p >= 0) & (p <= 1))
    loso = skill.evaluate_loso(trials)
    cpp = run_json([seg, "--jigsaws", JIGSAWS, "--loso"])["micro"]
    for which, key in ((0, ("score", "0.5")), (1, ("score", "1.0")), (3, ("gripper_only", "1.0"))):
        c, j = loso.pooled(which), cpp[key[0]][key[1]]
        assert (c.matched, c.detected, c.truth) == (j["matched"], j["detected"], j["truth"])
    assert [f.subject for f in loso.folds] == sorted({t.subject for t in trials})


def test_scorer_file_round_trip_and_training_is_deterministic(synthetic):
    scorer = skill.load_boundary_scorer(str(SCORER))
    back = skill.parse_boundary_scorer(skill.boundary_scorer_json(scorer), "back.json")
    assert np.array_equal(back.weights, scorer.weights) and back.threshold == scorer.threshold
    assert scorer.weights.shape == (skill.BOUNDARY_FEATURE_COUNT,)
    kin, tr = synthetic
    trial = skill.load_jigsaws_trial(str(kin), str(tr))
    a = skill.train_boundary_scorer([trial])
    b = skill.train_boundary_scorer([trial])
    assert np.array_equal(a.weights, b.weights) and a.threshold == b.threshold


def test_events_of_a_closed_form_recording():
    # 30 Hz: hold still 1 s, move 1 s at 50 mm/s, hold 1 s; the jaw closes at 1.5 s.
    t = np.arange(90) / 30.0
    x = np.clip(t - 1.0, 0.0, 1.0) * 0.05
    position = np.stack([x, np.zeros_like(x), np.zeros_like(x)], axis=1)
    quat = np.tile([0.0, 0.0, 0.0, 1.0], (90, 1))
    jaw = np.where(t < 1.5, 1.0, 0.1)
    arm = io.ArmTrack("left", t, position, quat, jaw)
    assert np.array_equal(arm.orientation, quat) and len(arm) == 90
    kinds = [(e.kind, e.sample) for e in skill.detect_events(arm)]
    assert (skill.EventKind.GRIPPER_CLOSE, 45) in kinds
    dwells = skill.detect_dwells(t, position)
    assert dwells[0][0] == 0 and 27 <= dwells[0][1] <= 31 and dwells[-1][1] == 90
    assert skill.EventKind.DWELL_END in [k for k, _ in kinds]


def test_score_boundaries_closed_form():
    s = skill.score_boundaries([1.0, 2.0, 5.0], [1.2, 4.0, 5.9], 0.95)  # one maximum matching
    assert s.precision == pytest.approx(2 / 3) and s.recall == pytest.approx(2 / 3)
    assert np.allclose(np.sort(s.offsets), [-0.9, -0.2])
    c = skill.count_boundaries([1.0, 2.0, 5.0], [1.2, 4.0, 5.9], 1.0)
    c += skill.count_boundaries([0.0], [0.4], 0.5)
    assert (c.matched, c.detected, c.truth) == (3, 4, 4)


def test_learn_and_knowledge_base_match_fulcrum_knot_tying(build_dir, tmp_path):
    subprocess.run([str(example(build_dir, "fulcrum-knot-tying")), "--out", str(tmp_path), "--no-figures"], check=True,
                   capture_output=True)
    demo = io.read_demonstration_csv(str(tmp_path / "demonstration.csv"))
    t = task.load_task(str(SOURCE_DIR / "examples/knot_tying/demonstration3.task.json"))
    env = skill.Environment()
    env.objects = {"site": np.eye(4)}
    r = skill.learn(t, demo, env)
    assert r.report.ok and r.report.status == fulcrum.Status.OK, r.report.reason
    assert len(r.knowledge.primitives) == len(t.tasklets)
    text = (tmp_path / "knowledge.json").read_text()
    assert skill.knowledge_base_json(r.knowledge) == text
    kb = skill.load_knowledge_base(str(tmp_path / "knowledge.json"))
    skill.save_knowledge_base(kb, str(tmp_path / "again.json"))
    assert (tmp_path / "again.json").read_text() == text
    seg = skill.segment_task(t, demo)
    assert seg.report.ok and [s.tasklet for s in seg.segments] == [s.tasklet for s in r.segmentation.segments]
    # A demonstration of the wrong task is refused with a reason, not raised.
    other = task.load_task(str(SOURCE_DIR / "examples/knot_tying/knot_tying.task.json"))
    refused = skill.learn(other, demo, env)
    assert not refused.report.ok and refused.report.reason


def test_bad_input(tmp_path):
    t = np.arange(5) / 30.0
    with pytest.raises(ValueError, match="position"):
        io.ArmTrack("left", t, np.zeros((5, 2)), np.tile([0, 0, 0, 1.0], (5, 1)), np.ones(5))
    with pytest.raises(ValueError, match="as many rows"):
        io.ArmTrack("left", t, np.zeros((4, 3)), np.tile([0, 0, 0, 1.0], (5, 1)), np.ones(5))
    with pytest.raises(fulcrum.InvalidInput):
        skill.parse_boundary_scorer('{"format": "fulcrum.boundary-scorer", "weights": [1e400]}', "s.json")
    with pytest.raises(fulcrum.InvalidInput):
        skill.load_jigsaws_trial(str(tmp_path / "none.txt"), str(tmp_path / "none.tr.txt"))
    scorer = skill.load_boundary_scorer(str(SCORER))
    with pytest.raises(ValueError, match="features"):
        scorer.probability(np.zeros((3, 5)))
    (tmp_path / "k.txt").write_text("1 2 3\n")
    with pytest.raises(fulcrum.InvalidInput) as e:
        io.read_jigsaws_demonstration(str(tmp_path / "k.txt"))
    assert "k.txt:1" in str(e.value)
    with pytest.raises(fulcrum.InvalidInput):
        skill.learn(task.Task(), io.Demonstration(), skill.Environment())  # no anchor


def test_the_rest_of_the_skill_and_io_bindings(build_dir, synthetic, tmp_path):
    kin, tr = synthetic
    masters = io.read_jigsaws_demonstration(str(kin), masters=True)
    slaves = io.read_jigsaws_demonstration(str(kin))
    assert [a.name for a in slaves.arms] == ["left", "right"] and slaves.arm("left") is not None
    assert slaves.arm("nobody") is None and len(masters.arms) == 2
    io.write_demonstration_csv(slaves, str(tmp_path / "d.csv"))
    back = io.read_demonstration_csv(str(tmp_path / "d.csv"))
    for a, b in zip(back.arms, slaves.arms):  # bit for bit
        assert np.array_equal(a.time, b.time) and np.array_equal(a.position, b.position)
        assert np.array_equal(a.jaw, b.jaw) and a.force.shape == (0, 3)
    trial = skill.load_jigsaws_trial(str(kin), str(tr))
    o = skill.BoundaryTrainingOptions()
    o.separations, o.threshold_steps = [1.0], 10
    made = skill.train_boundary_scorer([skill.LabelledTrial("x_S001", "S", trial.demo, trial.boundaries)], o)
    assert made.min_separation == 1.0 and made.trained_on
    c = skill.count_boundaries(skill.boundary_times(skill.segment_with_scorer(trial.demo, made)), trial.boundaries, 1.0)
    assert 0.0 <= c.score().f1 <= 1.0
    g = skill.GestureOptions()
    g.use_dwells = False
    assert skill.boundary_times(skill.segment_gestures(trial.demo, g)).tolist() == skill.gripper_baseline(trial.demo).tolist()
    subprocess.run([str(example(build_dir, "fulcrum-knot-tying")), "--out", str(tmp_path), "--no-figures"], check=True,
                   capture_output=True)
    kb = skill.parse_knowledge_base((tmp_path / "knowledge.json").read_text(), "kb.json")
    assert kb.anchor == "site" and kb.task.name and kb.general.rate == 1000.0
    kinds = {p.kind for p in kb.primitives}
    assert task.TaskletKind.PLANAR in kinds
    planar = next(p for p in kb.primitives if p.kind == task.TaskletKind.PLANAR)
    assert planar.waypoints.shape[1] == 3 and planar.start.shape == (4, 4) and planar.duration > 0
    env = skill.Environment()
    env.add_obstacle([0.0, 0.0, 0.01], 0.005)
    assert np.array_equal(env.obstacles[0][0], [0.0, 0.0, 0.01]) and env.obstacles[0][1] == 0.005
    with pytest.raises(fulcrum.InvalidInput):
        skill.parse_knowledge_base('{"format": "fulcrum-knowledge"}', "kb.json")


def test_a_task_with_relations_naming_missing_tasklets_is_refused_by_the_automaton():
    t = task.load_task(str(SOURCE_DIR / "examples/knot_tying/demonstration3.task.json"))
    r = task.Relation()
    r.a, r.b = 0, 99
    t.relations = t.relations + [r]
    with pytest.raises(fulcrum.InvalidInput, match="names tasklet 99"):
        skill.segment_task(t, io.Demonstration())
    env = skill.Environment()
    env.objects = {"site": np.eye(4)}
    with pytest.raises(fulcrum.InvalidInput, match="names tasklet 99"):
        skill.learn(t, io.Demonstration(), env)
