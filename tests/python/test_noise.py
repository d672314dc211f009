"""Noise injection (Eqs. 16-17) and its calibration to visibility (MODEL_NOTES §9, the paper's Fig. 9)."""

from __future__ import annotations

import numpy as np
import pytest

import jndmesh


@pytest.fixture(scope="module")
def bimba(real_mesh):
    return real_mesh("bimba_2502.ply")


def test_uniform_noise_moves_every_vertex_by_beta_along_its_signed_normal(bimba):
    noise = jndmesh.inject_noise(bimba, "uniform", beta=1e-3, seed=7)
    d = noise.vertices - np.asarray(bimba.vertices)
    np.testing.assert_allclose(np.linalg.norm(d, axis=1), 1e-3, rtol=1e-9)
    np.testing.assert_allclose(d, 1e-3 * noise.sign[:, None] * np.asarray(bimba.vertex_normals), atol=1e-15)
    np.testing.assert_allclose(noise.displacement, d, atol=1e-15)
    assert set(np.unique(noise.sign)) == {-1.0, 1.0}
    assert abs(noise.sign.mean()) < 0.06  # a fair coin over 2502 vertices (4.7 sigma would be 0.094)
    # Seeded: same seed, same noise; another seed, other signs.
    assert np.array_equal(noise.vertices, jndmesh.inject_noise(bimba, "uniform", beta=1e-3, seed=7).vertices)
    assert not np.array_equal(noise.sign, jndmesh.inject_noise(bimba, "uniform", beta=1e-3, seed=8).sign)


def test_roughness_and_jnd_modulations(bimba):
    rough = jndmesh.inject_noise(bimba, "roughness", beta=0.01, seed=2)
    np.testing.assert_allclose(rough.magnitude, 0.01 * jndmesh.roughness(bimba), rtol=1e-12)
    noise = jndmesh.inject_noise(bimba, "jnd", beta=0.5, seed=2)
    # The JND is taken along the direction each vertex actually moves (+n or -n).
    expected = jndmesh.jnd(bimba, direction=noise.sign[:, None] * np.asarray(bimba.vertex_normals)).threshold
    np.testing.assert_allclose(noise.magnitude, 0.5 * np.asarray(expected), rtol=1e-12)
    assert np.array_equal(noise.sign, rough.sign)  # same seed, same signs whatever the mode


def test_random_directions_are_unit_and_isotropic(bimba):
    noise = jndmesh.inject_noise(bimba, "uniform", beta=1.0, direction="random", seed=4)
    np.testing.assert_allclose(np.linalg.norm(noise.direction, axis=1), 1.0, rtol=1e-12)
    assert np.all(np.abs(noise.direction.mean(axis=0)) < 0.06)
    cov = np.cov(noise.direction.T)
    np.testing.assert_allclose(cov, np.eye(3) / 3, atol=0.03)
    given = jndmesh.inject_noise(bimba, "uniform", beta=1.0, direction=3.0 * noise.direction, seed=4)
    np.testing.assert_allclose(given.vertices, noise.vertices, atol=1e-14)


def test_jnd_noise_visibility_scales_with_beta(bimba):
    # Noise at beta times the JND along each move: every vertex's ϑ is beta, hence S = beta.
    for beta in (0.5, 2.0):
        noise = jndmesh.inject_noise(bimba, "jnd", beta=beta, seed=1)
        vis = jndmesh.visibility(bimba, noise.vertices, probabilities=False)
        assert vis.score == pytest.approx(beta, rel=1e-3)
        assert (vis.score < 1.0) == (beta < 1.0)


@pytest.mark.parametrize("name", ["bimba_2502.ply", "lion_vase_2502.ply"])
def test_calibration_reaches_visibility_and_jnd_noise_is_the_largest_invisible(real_mesh, name):
    mesh = real_mesh(name)
    cal = jndmesh.calibrate_noise(mesh, seed=5, samples=40_000)
    assert set(cal) == {"uniform", "roughness", "jnd"}
    for c in cal.values():
        # Injected at the calibrated beta, the noise is measured (independently, by visibility) at S = 1.
        assert c.score == pytest.approx(1.0, rel=2e-4)
        assert c.mrms > 0 and c.mrms_relative == pytest.approx(c.mrms / mesh.diagonal)
    assert cal["jnd"].beta == pytest.approx(1.0, rel=1e-12)  # the model's own prediction (paper: ~1)
    # Fig. 9: at the visibility threshold, JND modulation injects the most noise.
    assert cal["jnd"].mrms > cal["roughness"].mrms
    assert cal["jnd"].mrms > cal["uniform"].mrms
    # Just above the calibrated beta the noise is visible, just below it is not.
    u = cal["uniform"]
    for factor, visible in ((0.99, False), (1.01, True)):
        noisy = jndmesh.inject_noise(mesh, "uniform", beta=factor * u.beta, seed=5).vertices
        assert jndmesh.visibility(mesh, noisy, probabilities=False).visible == visible


def test_calibrating_one_mode_and_under_a_light_set(bimba):
    one = jndmesh.calibrate_noise(bimba, "uniform", seed=5, samples=10_000, verify=False)
    assert list(one) == ["uniform"] and np.isnan(one["uniform"].score)
    band = jndmesh.calibrate_noise(bimba, "uniform", seed=5, samples=10_000, lights=jndmesh.GrazingBandLights(n=16))
    assert band["uniform"].score == pytest.approx(1.0, rel=2e-4)
    # The band keeps the terminator out of each vertex's two-ring; the front light puts it on the
    # silhouette, where a few vertices decide S: there uniform noise passes unseen only at a smaller beta.
    assert band["uniform"].beta > one["uniform"].beta


def test_bad_input_raises(bimba):
    with pytest.raises(jndmesh.InputError, match="mode"):
        jndmesh.inject_noise(bimba, "gaussian", beta=1.0)
    with pytest.raises(jndmesh.InputError, match="beta"):
        jndmesh.inject_noise(bimba, "uniform", beta=-1.0)
    with pytest.raises(jndmesh.InputError, match="beta"):
        jndmesh.inject_noise(bimba, "uniform", beta=float("nan"))
    with pytest.raises(jndmesh.InputError, match="shape"):
        jndmesh.inject_noise(bimba, "uniform", beta=1.0, direction=np.ones((3, 3)))
    d = np.ones((bimba.n_vertices, 3))
    d[17] = 0.0
    with pytest.raises(jndmesh.InputError, match="vertex 17"):
        jndmesh.inject_noise(bimba, "uniform", beta=1.0, direction=d)
    with pytest.raises(jndmesh.InputError, match="direction"):
        jndmesh.inject_noise(bimba, "uniform", beta=1.0, direction="tangent")
    with pytest.raises(jndmesh.InputError, match="mode"):
        jndmesh.calibrate_noise(bimba, ["uniform", "pink"])
    igl = pytest.importorskip("igl")
    V, F = igl.icosahedron()  # roughness 0 everywhere: roughness noise can never become visible
    with pytest.raises(jndmesh.InputError, match="roughness noise"):
        jndmesh.calibrate_noise(jndmesh.Mesh(V, F), "roughness", verify=False)


def test_noise_reports_its_saturated_vertices(sample_mesh):
    """Noise.saturated: the vertices whose JND along their noise direction is the cap (they move by beta
    times 0.1 D); the same flags as jnd's along those directions. None for the other modes."""
    from jndmesh.noise import noise_pattern

    scene = jndmesh.Scene()  # the front light: the unlit back saturates
    noise = jndmesh.inject_noise(sample_mesh, "jnd", beta=0.5, seed=3, scene=scene)
    sign, d = noise_pattern(sample_mesh, "normal", 3)
    r = jndmesh.jnd(sample_mesh, scene, direction=sign[:, None] * d)
    assert noise.saturated.dtype == bool and noise.saturated.shape == (sample_mesh.n_vertices,)
    np.testing.assert_array_equal(noise.saturated, np.asarray(r.saturated, dtype=bool))
    assert 0 < noise.saturated.sum() < sample_mesh.n_vertices
    np.testing.assert_allclose(noise.magnitude[noise.saturated], 0.5 * 0.1 * sample_mesh.diagonal, rtol=1e-12)
    assert jndmesh.inject_noise(sample_mesh, "uniform", beta=1e-3).saturated is None
