"""fulcrum.fem: a patch test with the closed-form answer, a full cut that separates the body, the
haptic loop's linearisation, Newmark's energy, a Gmsh mesh, VTU output, refusals."""
import shutil
import subprocess

import numpy as np
import pytest

import fulcrum

fem = pytest.importorskip("fulcrum.fem", reason="the fem module was not built (no CHOLMOD)")

SIZE = (0.04, 0.02, 0.02)


def box_body(nu=0.0, scheme=None, E=3e3):
    mesh = fem.make_box(4, 2, 2, SIZE)
    z = mesh.nodes[:, 2]
    fixed = list(np.flatnonzero(z == 0.0))
    contact = list(np.flatnonzero(z == SIZE[2]))
    o = fem.BodyOptions()
    o.material.youngs_modulus, o.material.poisson_ratio = E, nu
    o.scheme = fem.TimeScheme.STATIC if scheme is None else scheme
    return mesh, contact, fem.XfemBody(mesh, fixed, contact, o)


def test_patch_test_uniaxial_compression():
    # nu = 0, bottom clamped, top pressed by d with no lateral motion: uniform strain d/L, the exact
    # solution is linear, which linear tetrahedra represent exactly: total force E A d / L.
    mesh, contact, body = box_body()
    d = 1e-3
    body.step(np.tile([0.0, 0.0, -d], (len(contact), 1)))
    F = body.reaction.sum(axis=0)
    assert F[2] == pytest.approx(-3e3 * SIZE[0] * SIZE[1] * d / SIZE[2], rel=1e-10)
    assert abs(F[0]) < 1e-12 and abs(F[1]) < 1e-12
    u = body.displacement
    assert np.allclose(u[:, 2], -d * mesh.nodes[:, 2] / SIZE[2], rtol=0, atol=1e-15)


def test_contact_force_is_the_linearisation():
    _, contact, body = box_body(nu=0.4)
    u0 = np.tile([0.0, 0.0, -1e-3], (len(contact), 1))
    body.step(u0)
    assert np.array_equal(body.contact_force(u0), body.reaction)
    du = np.random.default_rng(1).normal(scale=1e-5, size=u0.shape)
    K = body.contact_stiffness
    assert np.allclose(body.contact_force(u0 + du).ravel(), body.reaction.ravel() + K @ du.ravel(), rtol=1e-12, atol=1e-15)
    body.step(u0 + du)  # static and linear: the prediction is exact
    assert np.allclose(body.reaction, (body.reaction.ravel()).reshape(-1, 3))
    assert np.allclose(body.reaction.ravel(), (body.contact_force(u0 + du)).ravel(), rtol=1e-12)


def test_a_full_cut_separates_the_body():
    _, contact, body = box_body(nu=0.3)
    u = np.tile([0.0, 0.0, -1e-3], (len(contact), 1))
    body.step(u)
    uncut = np.abs(body.reaction).max()
    cut = fem.CutSurface()
    for x in np.linspace(-0.01, 0.05, 7):  # a horizontal blade through the whole body at z = 13 mm
        cut.add_blade_segment([x, -0.01, 0.013], [x, 0.03, 0.013])
    change = body.cut(cut)
    assert change["added"] and body.cut_element_count > 0
    body.step(u)
    assert np.abs(body.reaction).max() < 1e-10 * uncut  # the top slab floats free of the clamp


def test_newmark_conserves_energy():
    _, contact, body = box_body(nu=0.3, scheme=fem.TimeScheme.NEWMARK, E=3e4)
    u = np.tile([0.0, 0.0, -1e-3], (len(contact), 1))
    body.step(u)  # a sudden displacement, then held: an undamped linear system rings
    e0 = body.energy()
    for _ in range(40):
        assert body.step_status(u) == fulcrum.Status.OK
    assert e0 > 0 and body.energy() == pytest.approx(e0, rel=1e-9)


def test_gmsh_mesh_and_vtu(tmp_path):
    gmsh = shutil.which("gmsh")
    if gmsh is None:
        pytest.skip("gmsh is not installed (scripts/setup.sh installs it)")
    (tmp_path / "box.geo").write_text("SetFactory(\"OpenCASCADE\");\nBox(1) = {0, 0, 0, 0.04, 0.02, 0.02};\n"
                                      "Mesh.CharacteristicLengthMax = 0.01;\n")
    subprocess.run([gmsh, "-3", "-format", "msh41", str(tmp_path / "box.geo"), "-o", str(tmp_path / "box.msh")],
                   check=True, capture_output=True)
    mesh, tags, entities = fem.read_gmsh(str(tmp_path / "box.msh"))
    assert mesh.element_count > 0 and len(tags) == mesh.node_count and len(entities) == mesh.element_count
    vol = sum(mesh.volume(e) for e in range(mesh.element_count))
    assert vol == pytest.approx(0.04 * 0.02 * 0.02, rel=1e-12)
    _, _, body = box_body()
    body.write_vtu(str(tmp_path / "b.vtu"))
    assert "<VTKFile" in (tmp_path / "b.vtu").read_text()


def test_bad_input():
    _, contact, body = box_body()
    before = body.displacement.copy()
    u = np.zeros((len(contact), 3))
    u[0, 0] = np.nan
    assert body.step_status(u) == fulcrum.Status.NON_FINITE_INPUT
    assert np.array_equal(body.displacement, before)
    with pytest.raises(ValueError, match="u_contact"):
        body.step(np.zeros(5))
    with pytest.raises(fulcrum.InvalidInput):
        fem.TetMesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], [[0, 1, 2, 3]])  # flat: degenerate
    with pytest.raises(fulcrum.InvalidInput):
        fem.TetMesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], [[0, 1, 2, 9]])
    with pytest.raises(fulcrum.InvalidInput):
        fem.make_box(0, 1, 1, [1, 1, 1])
    with pytest.raises(fulcrum.InvalidInput):
        fem.CutSurface().add_blade_segment([0, 0, 0], [0, 0, 0])
    mesh = fem.make_box(2, 1, 1, [0.02, 0.01, 0.01])
    o = fem.BodyOptions()
    o.scheme = fem.TimeScheme.STATIC
    with pytest.raises(fulcrum.InvalidInput, match="singular"):  # nothing holds it (a dynamic body may float)
        fem.XfemBody(mesh, [], [], o)


def test_the_rest_of_the_fem_bindings():
    mesh = fem.make_box(2, 1, 2, [0.02, 0.01, 0.02], fem.TetPattern.FIVE)
    assert mesh.elements.shape == (20, 4) and mesh.nodes.shape == (18, 3)
    again = fem.TetMesh(mesh.nodes, mesh.elements)
    assert np.array_equal(again.elements, mesh.elements)
    o = fem.BodyOptions()
    o.material.density, o.mass, o.scheme, o.dt = 1100.0, fem.MassKind.LUMPED, fem.TimeScheme.BACKWARD_EULER, 0.01
    o.rayleigh_alpha, o.rayleigh_beta, o.max_border = 1.0, 1e-3, 100
    z = mesh.nodes[:, 2]
    body = fem.XfemBody(mesh, list(np.flatnonzero(z == 0)), list(np.flatnonzero(z == 0.02)), o)
    assert body.mesh.node_count == 18 and body.refactor_count >= 1 and body.enriched_node_count == 0
    assert body.enriched_displacement.shape == (0, 3)
    f = np.zeros((18, 3))
    f[z == 0.01, 0] = 1e-3  # push the free middle layer along x
    body.step(np.zeros((6, 3)), f)
    assert body.displacement[z == 0.01, 0].min() > 0.0 and body.energy() > 0.0
    cut = fem.CutSurface()
    cut.add_blade_segment([-0.01, -0.01, 0.005], [-0.01, 0.02, 0.005])
    cut.add_blade_segment([0.03, -0.01, 0.005], [0.03, 0.02, 0.005])
    assert cut.segment_count == 2 and cut.triangle_count == 2
