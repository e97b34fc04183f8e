"""fulcrum.vision against independent formulas written here in NumPy: the plumb_bob model, the
interaction matrix by finite differences of the projection, the laws against numpy.linalg.pinv."""
import numpy as np
import pytest

import fulcrum
from fulcrum import vision as v

RNG = np.random.default_rng(7)


def camera():
    c = v.PinholeCamera()
    c.fx, c.fy, c.cx, c.cy = 810.0, 790.0, 330.0, 245.0
    c.k1, c.k2, c.p1, c.p2, c.k3 = -0.21, 0.05, 1e-3, -2e-3, 0.01
    return c


def plumb_bob(c, P):
    x, y = P[0] / P[2], P[1] / P[2]
    r2 = x * x + y * y
    radial = 1 + c.k1 * r2 + c.k2 * r2**2 + c.k3 * r2**3
    xd = x * radial + 2 * c.p1 * x * y + c.p2 * (r2 + 2 * x * x)
    yd = y * radial + c.p1 * (r2 + 2 * y * y) + 2 * c.p2 * x * y
    return np.array([c.fx * xd + c.cx, c.fy * yd + c.cy])


def rig():
    r = v.StereoRig()
    r.left, r.right = camera(), camera()
    T = np.eye(4)
    a = 0.03
    T[:3, :3] = [[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]]
    T[:3, 3] = [-0.005, 0.0002, 0.0001]
    r.T_R_L = T
    return r


def test_projection_and_normalisation():
    c = camera()
    for _ in range(50):
        P = np.array([RNG.uniform(-0.02, 0.02), RNG.uniform(-0.015, 0.015), RNG.uniform(0.05, 0.15)])
        px = c.project(P)
        assert np.allclose(px, plumb_bob(c, P), rtol=0, atol=1e-9)
        assert np.allclose(c.normalize(px), P[:2] / P[2], rtol=0, atol=1e-12)
    status, px = c.project_status([0.2, 0.0, 0.05])
    assert status == fulcrum.Status.OUT_OF_RANGE and not c.in_image(px)
    with pytest.raises(fulcrum.StatusError) as e:
        c.project([0.0, 0.0, -0.1])
    assert e.value.status == fulcrum.Status.INVALID_ARGUMENT
    with pytest.raises(fulcrum.StatusError) as e:
        c.project([np.nan, 0.0, 0.1])
    assert e.value.status == fulcrum.Status.NON_FINITE_INPUT


def test_triangulation_recovers_the_point():
    r = rig()
    T = r.T_R_L
    for _ in range(50):
        P = np.array([RNG.uniform(-0.02, 0.02), RNG.uniform(-0.015, 0.015), RNG.uniform(0.05, 0.15)])
        Pr = T[:3, :3] @ P + T[:3, 3]
        xl, xr = P[:2] / P[2], Pr[:2] / Pr[2]
        assert np.allclose(r.triangulate_midpoint(xl, xr), P, rtol=0, atol=1e-12)
        assert np.allclose(r.triangulate_linear(xl, xr), P, rtol=0, atol=1e-12)
        assert r.reprojection_error(P, r.left.project(P), r.right.project(Pr)) < 1e-9
    bad = np.eye(4)
    bad[0, 0] = 1.1
    with pytest.raises(fulcrum.InvalidInput) as e:
        r.T_R_L = bad
    assert e.value.item == "T_R_L"


def point_motion(P, xi):
    """The point in a frame moving with twist (v, w) (expressed in itself): dP/dt = -v - w x P."""
    return -xi[:3] - np.cross(xi[3:], P)


def test_point_interaction_is_the_derivative_of_the_projection():
    for _ in range(20):
        P = np.array([RNG.uniform(-0.02, 0.02), RNG.uniform(-0.02, 0.02), RNG.uniform(0.05, 0.2)])
        L = v.point_interaction(P[0] / P[2], P[1] / P[2], P[2])
        xi = RNG.normal(size=6)
        h = 1e-7
        Pp, Pm = P + h * point_motion(P, xi), P - h * point_motion(P, xi)
        fd = (Pp[:2] / Pp[2] - Pm[:2] / Pm[2]) / (2 * h)
        assert np.allclose(L @ xi, fd, rtol=1e-6, atol=1e-7)
    x = np.array([[0.1, 0.05], [-0.1, 0.02]])
    Ls = v.stacked_interaction(x, [0.1, 0.2])
    assert Ls.shape == (4, 6) and np.array_equal(Ls[2:], v.point_interaction(-0.1, 0.02, 0.2))


def test_stereo_interaction_and_both_laws():
    r = rig()
    T = r.T_R_L
    P = np.array([0.004, -0.003, 0.09])
    Pr = T[:3, :3] @ P + T[:3, 3]
    L = v.stereo_interaction(P[:2] / P[2], P[2], Pr[:2] / Pr[2], Pr[2], T)
    assert np.linalg.matrix_rank(L, tol=1e-9 * np.linalg.norm(L)) == 3
    e = np.array([1e-3, -2e-3, 1.5e-3, -1e-3])
    xi = v.stereo_point_velocity(P, e, T, 0.5)
    assert np.allclose(xi, -0.5 * np.linalg.pinv(L, rcond=1e-9) @ e, rtol=1e-9, atol=1e-12)
    o = v.LawOptions()
    o.gain, o.rank = 0.5, 3
    xi_generic, rank = v.ibvs_velocity(L, e, o)
    assert rank == 3 and np.allclose(xi_generic, xi, rtol=1e-9, atol=1e-12)
    # Eye-to-hand: the tool's own velocity is the point's apparent motion M xi under the rig's twist.
    vel = v.stereo_point_motion(P, e, T, 0.5)
    assert np.allclose(vel, point_motion(P, xi), rtol=1e-9, atol=1e-12)


def test_generic_law_on_four_points_is_minus_gain_pinv():
    x = np.array([[0.1, 0.1], [-0.1, 0.1], [-0.1, -0.1], [0.1, -0.1]])
    L = v.stacked_interaction(x, [0.1, 0.12, 0.11, 0.09])
    e = RNG.normal(scale=1e-2, size=8)
    xi, rank = v.ibvs_velocity(L, e)
    assert rank == 6 and np.allclose(xi, -0.5 * np.linalg.pinv(L) @ e, rtol=1e-10, atol=1e-13)
    status, (zero, _) = v.ibvs_velocity_status(np.zeros((8, 6)), e)
    assert status == fulcrum.Status.RANK_DEFICIENT and not zero.any()


def test_bad_input():
    with pytest.raises(ValueError, match="L"):
        v.ibvs_velocity(np.zeros((3, 6)), np.zeros(3))
    with pytest.raises(ValueError, match="e"):
        v.ibvs_velocity(np.eye(8, 6), np.zeros(7))
    with pytest.raises(fulcrum.StatusError) as e:
        v.point_interaction(0.1, 0.1, 0.0)
    assert e.value.status == fulcrum.Status.INVALID_ARGUMENT
    with pytest.raises(fulcrum.StatusError) as e:
        v.stereo_point_velocity([0, 0, 0.1], [np.inf, 0, 0, 0], np.eye(4), 0.5)
    assert e.value.status == fulcrum.Status.NON_FINITE_INPUT
    with pytest.raises(ValueError, match="P_left"):
        v.stereo_point_motion([0, 0.1], [0, 0, 0, 0], np.eye(4), 0.5)


def test_distortion_is_the_formula():
    c = camera()
    x = np.array([0.1, -0.07])
    d = c.distort(x)
    r2 = x @ x
    radial = 1 + c.k1 * r2 + c.k2 * r2**2 + c.k3 * r2**3
    assert np.allclose(d, [x[0] * radial + 2 * c.p1 * x[0] * x[1] + c.p2 * (r2 + 2 * x[0] ** 2),
                           x[1] * radial + c.p1 * (r2 + 2 * x[1] ** 2) + 2 * c.p2 * x[0] * x[1]], rtol=0, atol=1e-16)
    assert c.width == 640 and c.height == 480 and c.in_image([c.cx, c.cy])


def _rot(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def test_stereo_point_law_keeps_rank_three():
    T = rig().T_R_L
    P = np.array([0.01, -0.004, 0.09])
    Pr = T[:3, :3] @ P + T[:3, 3]
    # a right depth half the truth: the plain matrix is rank 4
    L = v.stereo_interaction(P[:2] / P[2], P[2], Pr[:2] / Pr[2], 0.5 * Pr[2], T)
    e = np.array([0.01, 0.002, 0.011, 0.0])
    _, r_plain = v.ibvs_velocity(L, e)
    xi, r = v.ibvs_velocity(L, e, stereo_point=True)
    assert r_plain == 4 and r == 3
    U, S, Vt = np.linalg.svd(L)
    L3 = (U[:, :3] * S[:3]) @ Vt[:3]
    np.testing.assert_allclose(xi, -0.5 * np.linalg.pinv(L3) @ e, atol=1e-10)
    with pytest.raises(ValueError):
        v.ibvs_velocity(np.zeros((2, 6)), np.zeros(2), stereo_point=True)


def test_stereo_rotation_refiner_recovers_a_turned_right_camera():
    model = rig().T_R_L
    dR = _rot([0.2, 1.0, -0.1], np.radians(5))
    truth = np.eye(4)
    truth[:3, :3] = dR @ model[:3, :3]
    truth[:3, 3] = dR @ model[:3, 3]
    ref = v.StereoRotationRefiner(model)
    for _ in range(50):
        P = np.array([RNG.uniform(-0.02, 0.02), RNG.uniform(-0.02, 0.02), RNG.uniform(0.06, 0.11)])
        Pr = truth[:3, :3] @ P + truth[:3, 3]
        assert ref.add(P, P[:2] / P[2], Pr[:2] / Pr[2]) == fulcrum.Status.OK
    R_err = ref.refined[:3, :3].T @ truth[:3, :3]
    assert np.arccos(min(1.0, (np.trace(R_err) - 1) / 2)) < 1e-3
    assert ref.count == 50
    assert ref.add([0, 0, np.nan], [0, 0], [0, 0]) == fulcrum.Status.NON_FINITE_INPUT


def test_registration_estimator_against_numpy_procrustes():
    T = np.eye(4)
    T[:3, :3] = _rot([1, -2, 0.5], np.radians(30))
    T[:3, 3] = [0.004, -0.008, 0.005]
    opt = v.RegistrationOptions()
    opt.prior_spread = 0.0
    est = v.RegistrationEstimator(opt)
    assert est.estimate_status()[0] == fulcrum.Status.NOT_READY
    src = RNG.uniform(-0.015, 0.015, (40, 3)) + [0, 0, 0.08]
    dst = src @ T[:3, :3].T + T[:3, 3] + RNG.normal(0, 1e-4, (40, 3))
    for a, b in zip(src, dst):
        assert est.add(a, b) == fulcrum.Status.OK
    E, rms = est.estimate()
    # Kabsch in NumPy
    ms, md = src.mean(0), dst.mean(0)
    U, _, Vt = np.linalg.svd((dst - md).T @ (src - ms))
    D = np.diag([1, 1, np.linalg.det(U @ Vt)])
    R = U @ D @ Vt
    np.testing.assert_allclose(E[:3, :3], R, atol=1e-12)
    np.testing.assert_allclose(E[:3, 3], md - R @ ms, atol=1e-12)
    assert 0 < rms < 3e-4
