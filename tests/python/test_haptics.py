"""fulcrum.haptics: eq. (23) and its identification, against numpy.linalg.lstsq."""
import numpy as np
import pytest

import fulcrum
from fulcrum import haptics as h

RNG = np.random.default_rng(11)

TRUE = (450.0, 2.0e4, 0.12)  # eps [N/m], tau [N s/m^2], m g [N]


def experiment(noise=0.0, seed=3):
    rng = np.random.default_rng(seed)
    t = np.linspace(0, 4, 400)
    r = 0.01 * t + 0.002 * np.sin(3 * t)      # varying speed: the three parameters separate
    r_dot = 0.01 + 0.006 * np.cos(3 * t)
    f = TRUE[0] * r + TRUE[1] * r_dot * r + TRUE[2] + rng.normal(scale=noise, size=t.size)
    return r, r_dot, f


def test_model_is_eq_23():
    m = h.IncisionForceModel(h.IncisionForceParams(*TRUE), 0.001)
    assert m.force(0.011, 0.02) == pytest.approx(TRUE[0] * 0.01 + TRUE[1] * 0.02 * 0.01 + TRUE[2], rel=1e-15)
    assert np.array_equal(h.incision_regressor(0.011, 0.02, 0.001), [0.011 - 0.001, 0.02 * (0.011 - 0.001), 1.0])
    r, r_dot, _ = experiment()
    assert np.allclose(m.force_many(r, r_dot), TRUE[0] * (r - 0.001) + TRUE[1] * r_dot * (r - 0.001) + TRUE[2])


def test_batch_identification_equals_lstsq():
    r, r_dot, f = experiment(noise=0.02)
    fit = h.identify_incision_force(r, r_dot, f, 0.0)
    phi = np.stack([r, r_dot * r, np.ones_like(r)], axis=1)
    theta, *_ = np.linalg.lstsq(phi, f, rcond=None)
    assert np.allclose(fit.params.vector(), theta, rtol=1e-9)
    sigma2 = np.sum((f - phi @ theta) ** 2) / (len(f) - 3)
    se = np.sqrt(sigma2 * np.diag(np.linalg.inv(phi.T @ phi)))
    assert np.allclose(fit.standard_error.vector(), se, rtol=1e-6)
    assert fit.samples == len(f) and fit.rms_residual == pytest.approx(0.02, rel=0.2)


def test_recursive_identification_without_forgetting_reaches_the_batch_answer():
    r, r_dot, f = experiment(noise=0.0)
    o = h.RlsOptions()
    o.forgetting = 1.0
    o.initial_covariance = 1e8
    o.max_covariance_trace = 1e9
    rls = h.RecursiveIncisionIdentifier(h.IncisionForceParams(100.0, 0.0, 0.0), 0.0, o)
    rls.update_many(r, r_dot, f)
    assert rls.samples == len(r)
    assert np.allclose(rls.params.vector(), TRUE, rtol=1e-4)
    before = rls.params.vector()
    assert rls.update_status(np.nan, 0.0, 1.0) == fulcrum.Status.NON_FINITE_INPUT
    assert np.array_equal(rls.params.vector(), before) and rls.samples == len(r)
    with pytest.raises(fulcrum.StatusError):
        rls.update(0.0, np.inf, 1.0)


def test_bad_input():
    with pytest.raises(fulcrum.InvalidInput):
        h.IncisionForceModel(h.IncisionForceParams(-1.0, 0.0, 0.0))
    with pytest.raises(fulcrum.InvalidInput):
        h.IncisionForceModel(h.IncisionForceParams(np.nan, 0.0, 0.0))
    r = np.linspace(0, 0.02, 50)
    with pytest.raises(fulcrum.InvalidInput, match="speed"):  # constant speed: tau and eps do not separate
        h.identify_incision_force(r, np.full(50, 0.01), 400 * r, 0.0)
    with pytest.raises(ValueError, match="one length"):
        h.identify_incision_force(r, r, r[:10], 0.0)
    o = h.RlsOptions()
    o.forgetting = 1.5
    with pytest.raises(fulcrum.InvalidInput):
        h.RecursiveIncisionIdentifier(h.IncisionForceParams(), 0.0, o)


def test_the_rest_of_the_haptics_bindings():
    r, r_dot, f = experiment(noise=0.01)
    o = h.RlsOptions()
    o.adapt = [True, False, False]  # eps alone on-line, the others from the batch fit
    assert o.adapt == [True, False, False]
    fit = h.identify_incision_force(r, r_dot, f, 0.0)
    rls = h.RecursiveIncisionIdentifier(fit.params, 0.0, o)
    rls.update_many(r, r_dot, f)
    assert rls.params.friction == fit.params.friction and rls.uncertainty.friction == 0.0
    assert rls.uncertainty.stiffness > 0 and rls.covariance.shape == (3, 3)
    m = h.IncisionForceModel(fit.params, 0.0)
    assert m.start == 0.0 and m.params.stiffness == fit.params.stiffness
    assert "IncisionForceParams(" in repr(fit.params)


def test_contact_laws_against_their_formulas():
    p = h.ContactParams()
    p.stiffness, p.damping, p.exponent, p.reference_depth, p.surface = 800.0, 3.0, 1.5, 0.004, 0.001
    x, v = 0.006, 0.02
    d = x - p.surface
    assert h.contact_force(p, x, v) == pytest.approx(800.0 * 0.004 * (d / 0.004) ** 1.5 + 3.0 * v, rel=1e-14)
    p.law = h.ContactLaw.HUNT_CROSSLEY
    p.damping = 0.5
    assert h.contact_force(p, x, v) == pytest.approx(800.0 * 0.004 * (d / 0.004) ** 1.5 * (1 + 0.5 * v), rel=1e-14)
    assert h.contact_force(p, 0.0, -0.01) == 0.0  # free air
    p.stiffness = float("nan")
    assert h.validate_contact(p) == fulcrum.Status.NON_FINITE_INPUT
    with pytest.raises(fulcrum.StatusError):
        h.contact_force(p, x, v)
    with pytest.raises(fulcrum.InvalidInput):
        h.AdaptiveContactModel(p)


def test_adaptive_contact_model_finds_stiffness_and_surface():
    truth = h.ContactParams()
    truth.stiffness, truth.damping, truth.surface = 1500.0, 2.0, 0.0015  # the prior: 1000 N/m at 0
    model = h.AdaptiveContactModel(h.ContactParams())
    for k in range(3000):  # 3 s of 1 kHz presses, 0 to 8 mm
        t = k * 1e-3
        x = 0.004 * (1 - np.cos(2 * np.pi * t))
        v = 0.004 * 2 * np.pi * np.sin(2 * np.pi * t)
        model.report(x, v, h.contact_force(truth, x, v))
        model.predict(x, v)
    assert model.params.stiffness == pytest.approx(1500.0, rel=0.05)
    assert model.params.surface == pytest.approx(0.0015, abs=2e-4)
    assert model.adaptations > 1000 and model.relocations >= 1
    assert model.force(0.006, 0.0) == pytest.approx(h.contact_force(truth, 0.006, 0.0), rel=0.05)


def test_cusum_detects_a_shift():
    c = h.CusumDetector()
    assert all(c.update(z) == h.CusumDetector.Change.NONE for z in RNG.normal(0, 1, 2000))
    changes = [c.update(5.0) for _ in range(5)]
    assert h.CusumDetector.Change.UP in changes
    opt = h.CusumOptions()
    opt.drift = 0.0
    with pytest.raises(fulcrum.InvalidInput):
        h.CusumDetector(opt)
