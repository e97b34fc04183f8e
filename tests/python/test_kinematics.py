"""fulcrum.kinematics: round trips, bad input, batches, arms and the gantry."""
import math

import numpy as np
import pytest

import fulcrum
from fulcrum import kinematics as k


def random_q(model, rng):
    return rng.uniform(model.limits.lower, model.limits.upper)


def test_version_is_the_projects(source_dir):
    text = (source_dir / "CMakeLists.txt").read_text()
    import re
    assert fulcrum.__version__ == re.search(r"project\(fulcrum VERSION ([0-9.]+)", text).group(1)


def test_robot_models():
    assert k.known_robots() == ["rv6sl", "rv6s", "irb2400", "kr6r700", "tx40", "r2000ib"]
    rv = k.robot_model("rv6sl")
    assert rv.name == "rv6sl"
    assert rv.home[2] == math.pi / 2
    assert rv.rated_speed.shape == (6,)
    rv.validate()
    with pytest.raises(fulcrum.InvalidInput) as e:
        k.robot_model("ur5")
    assert "unknown robot" in str(e.value) and "rv6sl" in str(e.value)
    assert e.value.item == "robot 'ur5'"
    assert isinstance(e.value, ValueError)


def test_forward_inverse_round_trip_every_branch():
    rng = np.random.default_rng(20261222)
    for name in k.known_robots():
        m = k.robot_model(name)
        for _ in range(200):
            q = random_q(m, rng)
            T = k.forward(m.geometry, q)
            assert T.shape == (4, 4)
            sol = k.inverse(m.geometry, T)
            assert sol.q.shape == (8, 6) and sol.valid.shape == (8,) and sol.count >= 1
            for b in np.flatnonzero(sol.valid):
                assert np.abs(k.forward(m.geometry, sol.q[b]) - T).max() < 1e-12
            # the configuration itself is among the branches (mod 2 pi)
            d = np.abs(np.angle(np.exp(1j * (sol.q[sol.valid] - q)))).max(axis=1)
            assert d.min() < 1e-9
            qn, branch = k.nearest(sol, m.limits, q)
            assert np.abs(qn - q).max() < 1e-9 and sol.valid[branch]


def test_statuses_raise_or_return():
    rv = k.robot_model("rv6sl")
    bad = np.zeros(6)
    bad[3] = np.nan
    with pytest.raises(fulcrum.StatusError) as e:
        k.forward(rv.geometry, bad)
    assert e.value.status == fulcrum.Status.NON_FINITE_INPUT
    assert "non-finite" in str(e.value)
    status, T = k.forward_status(rv.geometry, bad)
    assert status == fulcrum.Status.NON_FINITE_INPUT and T is None
    far = np.eye(4)
    far[0, 3] = 5.0  # 5 m away
    with pytest.raises(fulcrum.StatusError) as e:
        k.inverse(rv.geometry, far)
    assert e.value.status == fulcrum.Status.UNREACHABLE
    status, sol = k.inverse_status(rv.geometry, far)
    assert status == fulcrum.Status.UNREACHABLE and sol is None
    skew = np.eye(4)
    skew[0, 1] = 0.1
    with pytest.raises(fulcrum.StatusError) as e:
        k.inverse(rv.geometry, skew)
    assert e.value.status == fulcrum.Status.NOT_NORMALIZED
    # NaN in the parameter struct: a status, not NaN outputs
    g = rv.geometry
    g.c2 = float("nan")
    with pytest.raises(fulcrum.StatusError) as e:
        k.forward(g, np.zeros(6))
    assert e.value.status == fulcrum.Status.NON_FINITE_INPUT
    with pytest.raises(fulcrum.InvalidInput) as e:
        g.validate()
    assert "c2" in str(e.value)
    assert fulcrum.status_text(fulcrum.Status.UNREACHABLE) == "unreachable"


def test_wrong_shapes_name_the_argument():
    rv = k.robot_model("rv6sl")
    with pytest.raises(ValueError, match=r"q: expected shape \(6,\), got \(5,\)"):
        k.forward(rv.geometry, np.zeros(5))
    with pytest.raises(ValueError, match=r"T_base_flange: expected shape \(4, 4\), got \(3, 3\)"):
        k.inverse(rv.geometry, np.eye(3))
    with pytest.raises(ValueError, match=r"seed: expected shape"):
        k.inverse(rv.geometry, k.forward(rv.geometry, rv.home), seed=np.zeros(7))
    with pytest.raises(ValueError, match=r"T_base_flange: expected shape \(n, 4, 4\)"):
        k.inverse_batch(rv.geometry, np.zeros((3, 4)))
    with pytest.raises(ValueError, match=r"lower: expected shape"):
        k.JointLimits(np.zeros(5), np.ones(6))
    with pytest.raises(ValueError, match=r"q: expected an array of numbers|q: expected shape"):
        k.forward(rv.geometry, "abc")


def test_batch_equals_one_by_one_to_the_bit():
    rng = np.random.default_rng(7)
    m = k.robot_model("rv6sl")
    qs = [random_q(m, rng) for _ in range(500)]
    T = np.stack([k.forward(m.geometry, q) for q in qs])
    T[17, 0, 3] = 9.0  # unreachable
    q, valid, status = k.inverse_batch(m.geometry, T)
    assert q.shape == (500, 8, 6) and valid.shape == (500, 8) and status.shape == (500,)
    assert fulcrum.Status(int(status[17])) == fulcrum.Status.UNREACHABLE and not valid[17].any()
    for i in range(500):
        if i == 17:
            continue
        one = k.inverse(m.geometry, T[i])
        assert np.array_equal(one.valid, valid[i])
        assert np.array_equal(one.q[one.valid], q[i][valid[i]])


def test_arm_on_the_gantry():
    c = k.SystemConfig.paper_default()
    assert [a.name for a in c.arms] == ["left", "right", "endoscope", "assist"]
    assert c.arms[c.endoscope_index()].tool == "endoscope"
    a = c.arm("left")
    arm = c.make_arm("left")
    home_robot, home_instrument = a.home
    for d in (0.06, 0.08, 0.10):
        T = a.trocar.straight_tip(a.trocar.fulcrum + d * a.port_axis)
        q_robot, q_instrument = arm.solve(T, 0.2, home_robot, home_instrument)
        assert np.abs(arm.forward(q_robot, q_instrument) - T).max() < 1e-12
        assert arm.fulcrum_error(q_robot, q_instrument) < 1e-12
        assert q_instrument[3] == 0.2
        rcm = k.solve_rcm(a.trocar, a.instrument, T)
        assert abs(rcm.depth - (d - a.instrument.pitch_to_yaw - a.instrument.yaw_to_tip)) < 1e-12
    with pytest.raises(fulcrum.StatusError) as e:
        a.trocar.straight_tip(a.trocar.fulcrum)
    assert e.value.status == fulcrum.Status.TOO_CLOSE_TO_FULCRUM
    status, out = arm.solve_status(np.eye(4), 0.0, home_robot, home_instrument)
    assert status != fulcrum.Status.OK and out is None
    with pytest.raises(fulcrum.InvalidInput):
        c.arm("fifth")
