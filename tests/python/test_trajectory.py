"""fulcrum.trajectory: the four motions sampled to arrays; their ends, derivatives and refusals."""
import numpy as np
import pytest

import fulcrum
from fulcrum import trajectory as tr


def pose(p, angle=0.0):
    T = np.eye(4)
    c, s = np.cos(angle), np.sin(angle)
    T[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
    T[:3, 3] = p
    return T


def test_linear_motion_ends_shapes_and_finite_differences():
    m = tr.LinearMotion(pose([0, 0, 0]), pose([0.03, 0.01, -0.02], 0.4))
    assert m.duration > 0
    assert np.abs(m.sample(0.0)["pose"] - m.start_pose).max() < 1e-15
    assert np.abs(m.sample(m.duration)["pose"] - m.end_pose).max() < 1e-12
    t = np.linspace(0, m.duration, 201)
    d = m.sample_many(t)
    assert d["pose"].shape == (201, 4, 4) and d["twist"].shape == (201, 6) and d["s"].shape == (201,)
    assert d["s"][0] == 0 and d["s"][-1] == pytest.approx(1)
    # the linear velocity is the derivative of the position (central differences)
    h = t[1] - t[0]
    v_fd = (d["pose"][2:, :3, 3] - d["pose"][:-2, :3, 3]) / (2 * h)
    assert np.abs(v_fd - d["twist"][1:-1, :3]).max() < 1e-4
    slow = tr.LinearMotion(pose([0, 0, 0]), pose([0.03, 0.01, -0.02], 0.4), duration=2 * m.duration)
    assert slow.duration == pytest.approx(2 * m.duration)


def test_refusals():
    m = tr.LinearMotion(pose([0, 0, 0]), pose([0.01, 0, 0]))
    with pytest.raises(fulcrum.StatusError) as e:
        m.sample(m.duration + 1.0)
    assert e.value.status == fulcrum.Status.OUT_OF_RANGE
    with pytest.raises(fulcrum.StatusError) as e:
        m.sample(float("nan"))
    assert e.value.status == fulcrum.Status.NON_FINITE_INPUT
    with pytest.raises(fulcrum.InvalidInput, match="zero-length"):
        tr.LinearMotion(pose([0, 0, 0]), pose([0, 0, 0]))
    with pytest.raises(ValueError, match=r"T_b: expected shape \(4, 4\)"):
        tr.LinearMotion(pose([0, 0, 0]), np.eye(3))
    with pytest.raises(ValueError, match="times: expected a 1-D array"):
        m.sample_many(np.zeros((2, 2)))


def test_planar_spline_stays_in_its_plane_and_hits_its_ends():
    a = np.linspace(0, 1.5 * np.pi, 7)
    w = np.stack([0.02 * np.cos(a), 0.02 * np.sin(a), np.full_like(a, 0.1)], axis=1)
    m = tr.PlanarSplineMotion(w, np.eye(3), pose([0, 0, 0], 0.3)[:3, :3])
    d = m.sample_many(np.linspace(0, m.duration, 300))
    assert np.abs(d["pose"][:, 2, 3] - 0.1).max() < 1e-12
    assert np.abs(d["pose"][0, :3, 3] - w[0]).max() < 1e-12 and np.abs(d["pose"][-1, :3, 3] - w[-1]).max() < 1e-9
    with pytest.raises(ValueError, match="waypoints"):
        tr.PlanarSplineMotion(w[:1], np.eye(3), np.eye(3))
    with pytest.raises(fulcrum.InvalidInput, match="R_start"):
        tr.PlanarSplineMotion(w, 2 * np.eye(3), np.eye(3))


def test_force_restricted_motion_brakes_on_contact():
    watch = tr.ForceWatch()
    watch.threshold = 1.0
    m = tr.ForceRestrictedMotion(pose([0, 0, 0]), pose([0, 0, -0.03]), tr.CartesianLimits(), watch)
    cycle = 1e-3
    z, statuses = [], []
    for k in range(int(m.duration / cycle)):
        t = k * cycle
        f = [0, 0, 2.0 if t > 0.3 else 0.0]
        status, sample = m.step(t, f, t)
        statuses.append(status)
        z.append(sample["pose"][2, 3])
    assert m.stopped and statuses[0] == fulcrum.Status.OK and statuses[-1] == fulcrum.Status.THRESHOLD_REACHED
    assert z[-1] > -0.03 + 1e-3  # stopped short of the goal


def test_needle_arc_keeps_the_needle_centre_still():
    needle = tr.CircularNeedle()
    site = tr.StitchSite()
    T0 = tr.needle_entry_pose(needle, site)
    m = tr.NeedleArcMotion(T0, needle, site.normal, tr.ProfileLimits(1.0, 4.0))
    d = m.sample_many(np.linspace(0, m.duration, 50))
    centres = d["pose"] @ needle.T_tip_needle  # the needle frame; its origin is the circle's centre
    assert np.abs(centres[:, :3, 3] - centres[0, :3, 3]).max() < 1e-12
