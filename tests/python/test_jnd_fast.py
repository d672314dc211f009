"""The fast JND search against the reference search (MODEL_NOTES §7, JND issue: "the fast thresholds are
within 1 % of the reference on every vertex of two real meshes, with a fixed light and with 64 band
lights").

Both searches define the threshold the same way (the first crossing of tau on the scan grid, then the
bisection of its bracket to 1e-4); the fast one skips the lights and faces that bounds prove silent.
Where its bounds are rigorous and its bisection visits the same midpoints, the two agree to rounding:
the tests assert the issue's 1 % on every vertex and a much tighter 1e-6 on all but a handful."""

from __future__ import annotations

import numpy as np
import pytest

import jndmesh


def compare(mesh, scene, **kw):
    fast = jndmesh.jnd(mesh, scene, **kw)
    ref = jndmesh.jnd(mesh, scene, search="reference", **kw)
    assert fast.search == "fast" and ref.search == "reference"
    rel = np.abs(fast.threshold / ref.threshold - 1.0)
    return fast, ref, rel


def assert_agree(fast, ref, rel):
    worst = int(np.argmax(rel))
    assert rel.max() <= 0.01, (worst, fast.threshold[worst], ref.threshold[worst])
    # Rounding only: the same scan point and the same bisection path nearly everywhere.
    assert np.count_nonzero(rel > 1e-6) <= max(2, len(rel) // 1000), np.flatnonzero(rel > 1e-6)
    np.testing.assert_array_equal(fast.saturated, ref.saturated)
    assert np.mean(fast.light_index == ref.light_index) >= 0.99
    assert np.mean(fast.decided_by_dark_face == ref.decided_by_dark_face) >= 0.99
    # One evaluation per vertex more at most (the deciding face at the threshold) where nothing is
    # bounded (point lights, the gnomonic method); skipped scan points and lights elsewhere.
    assert fast.evaluations <= ref.evaluations + len(rel)


@pytest.mark.parametrize("name", ["bimba_2502.ply", "lion_vase_2502.ply"])
@pytest.mark.parametrize("lights", [None, jndmesh.GrazingBandLights(n=64)], ids=["front light", "64 band lights"])
def test_fast_matches_reference_on_real_meshes(real_mesh, name, lights):
    mesh = real_mesh(name)
    fast, ref, rel = compare(mesh, jndmesh.Scene(), lights=lights)
    assert_agree(fast, ref, rel)
    # Light-steps evaluated (each over only the faces the bounds cannot rule out): the bounds skip most
    # scan points of most lights.
    assert fast.evaluations < (1.0 if lights is None else 0.5) * ref.evaluations


@pytest.mark.parametrize(
    "scene_kw, jnd_kw",
    [
        ({"shading": "cell"}, {}),
        ({"shading": "flat"}, {}),
        ({"shading": "flat"}, {"lights": jndmesh.GrazingBandLights(n=32)}),
        ({}, {"lights": jndmesh.HemisphereLights(n=16)}),
        ({}, {"dark_faces": "ignore"}),
        ({"display": jndmesh.Display(black_luminance=0.0)}, {}),
        ({"method": "gnomonic"}, {}),
        ({"light": jndmesh.PointLight(position=(0.0, 0.5, 1.5))}, {}),
        ({"shading": "flat", "light": jndmesh.PointLight(position=(0.0, 0.5, 1.5))}, {}),
    ],
    ids=["cell", "flat", "flat 32 band", "16 hemisphere", "dark ignored", "black level 0", "gnomonic", "point light",
         "flat point light"],
)
def test_fast_matches_reference_in_every_setting(real_mesh, scene_kw, jnd_kw):
    mesh = real_mesh("bimba_2502.ply")
    fast, ref, rel = compare(mesh, jndmesh.Scene(**scene_kw), **jnd_kw)
    assert_agree(fast, ref, rel)


def test_fast_matches_reference_along_given_directions(real_mesh):
    mesh = real_mesh("bimba_2502.ply")
    rng = np.random.default_rng(7)
    directions = -np.asarray(mesh.vertex_normals) + 0.3 * rng.normal(size=(mesh.n_vertices, 3))
    fast, ref, rel = compare(mesh, jndmesh.Scene(), direction=directions)
    assert_agree(fast, ref, rel)


def test_tiny_rotations_are_bounded_near_the_terminator(real_mesh):
    """The rotation bound's chord, 2 sin(asin(x) / 2), was computed as sqrt(2 - 2 sqrt(1 - x^2)): 0 for
    x < ~1e-8, the late bisection steps of these vertices, whose deciding face lies at the terminator
    (Ymax ~ 2e-4: its contrast is steepest there). Once the bound on the threshold was tightened with the
    fitted regularity, that 0 let the face be skipped at a midpoint that crossed tau, and the fast
    thresholds came out one bisection step (5e-5) above the reference's."""
    mesh = real_mesh("bimba_8857.ply")
    vertices = [122, 5029, 6274]
    lights = jndmesh.HemisphereLights(n=64)
    fast = jndmesh.jnd(mesh, lights=lights, vertices=vertices)
    ref = jndmesh.jnd(mesh, lights=lights, vertices=vertices, search="reference")
    np.testing.assert_allclose(fast.threshold, ref.threshold, rtol=1e-9)
    np.testing.assert_array_equal(fast.light_index, ref.light_index)


@pytest.mark.parametrize("lights", [None, jndmesh.GrazingBandLights(n=4)], ids=["front light", "4 band lights"])
def test_threshold_bound_holds_when_the_csf_peaks_off_the_usual_range(real_mesh, lights):
    """The threshold bound is taken at the CSF's largest value over the frequencies a pattern can have.
    That used to be Barten's peak searched on [0.1, 30] cpd only: with a small b0 (peak far above 30 cpd)
    and a far viewer (Nyquist above 30 cpd) it was too small, and the bound, exact at that value, overshot
    T: 20 of bimba_2502's vertices came out above the reference, by up to 0.8 % (found by review)."""
    mesh = real_mesh("bimba_2502.ply")
    scene = jndmesh.Scene(csf=jndmesh.BartenCSF(b0=0.025, c=0.0), viewer=jndmesh.Viewer(distance_cm=400.0))
    fast, ref, rel = compare(mesh, scene, lights=lights)
    assert_agree(fast, ref, rel)


def test_fast_is_the_default_and_bad_search_is_rejected(sample_mesh):
    assert jndmesh.jnd(sample_mesh).search == "fast"
    with pytest.raises(jndmesh.InputError, match="search"):
        jndmesh.jnd(sample_mesh, search="quick")


def test_fast_light_set_is_deterministic_across_thread_counts(real_mesh, restore_threads):
    mesh = real_mesh("bimba_2502.ply")
    runs = []
    for n in (1, 2, 1):
        jndmesh.set_num_threads(n)
        r = jndmesh.jnd(mesh, lights=jndmesh.GrazingBandLights(n=16))
        runs.append((r.threshold.copy(), r.light_index.copy(), r.deciding_face.copy(), r.evaluations))
    for other in runs[1:]:
        np.testing.assert_array_equal(runs[0][0], other[0])
        np.testing.assert_array_equal(runs[0][1], other[1])
        np.testing.assert_array_equal(runs[0][2], other[2])
        assert runs[0][3] == other[3]


@pytest.mark.parametrize("seed", range(6))
def test_fast_matches_reference_in_random_scenes(real_mesh, seed):
    """The bounds must hold whatever the light, viewer, black level, shading, tau, dark-face setting,
    light set and direction: a bound that fails shows up as a threshold the reference does not find."""
    rng = np.random.default_rng(seed)
    mesh = real_mesh(["bimba_2502.ply", "lion_vase_2502.ply", "bunny_3301.ply"][seed % 3])
    d = rng.normal(size=3)
    scene = jndmesh.Scene(
        light=jndmesh.DirectionalLight(tuple(d / np.linalg.norm(d)), energy=float(rng.uniform(0.2, 1.0))),
        viewer=jndmesh.Viewer(distance_cm=float(rng.uniform(20, 150))),
        display=jndmesh.Display(black_luminance=float(rng.choice([0.0, 0.3, 1.0])),
                                black_scaling=["with_light", "fixed"][seed // 2 % 2]),
        shading=str(rng.choice(["smooth", "cell", "flat"])),
    )
    lights = [None, jndmesh.GrazingBandLights(n=4), jndmesh.HemisphereLights(n=4)][seed % 3 if seed >= 3 else 0]
    direction = rng.normal(size=(mesh.n_vertices, 3)) if seed % 2 else "normal"
    fast, ref, rel = compare(mesh, scene, tau=float(rng.choice([0.5, 0.95, 0.99])), lights=lights,
                             dark_faces=str(rng.choice(["count", "ignore"])), direction=direction)
    assert_agree(fast, ref, rel)


def test_shaded_cosines_never_exceed_one(sample_mesh):
    """Cell shading quantizes ceil(K Y) / K: a cosine rounded 1 ulp above 1 used to land in a band above
    the top, a spurious contrast that set thresholds of 1e-6 D (found by the randomized comparison)."""
    rng = np.random.default_rng(3)
    for _ in range(40):
        d = rng.normal(size=3)
        scene = jndmesh.Scene(shading="cell", light=jndmesh.DirectionalLight(tuple(d / np.linalg.norm(d))))
        a = jndmesh.analyze(sample_mesh, scene)
        top = a.black_luminance + a.global_luminance
        assert np.all(np.asarray(a.luminance_max) <= top * (1 + 1e-15))


@pytest.mark.parametrize("shading", ["smooth", "cell"])
@pytest.mark.parametrize("distance", [0.15, 0.6, 2.0], ids=["close light", "near light", "far light"])
def test_point_light_bounds_keep_the_reference_thresholds(real_mesh, shading, distance):
    """Under a point light the fast search bounds each face with the light's spread across it added to
    its normals' rotation (jnd_fast_point.cpp): the bounds hold for what the extremes' search finds, so
    the thresholds, lights, deciding faces and dark flags are the reference's exactly, for lights from
    0.15 to 2 diagonals away (every fifth vertex of two meshes: the reference's point light is slow)."""
    for name in ("bimba_2502.ply", "lion_vase_2502.ply"):
        mesh = real_mesh(name)
        V = np.asarray(mesh.vertices)
        D = float(np.linalg.norm(V.max(0) - V.min(0)))
        position = V.mean(0) + distance * D * np.array([0.3, 0.5, 0.8]) / np.linalg.norm([0.3, 0.5, 0.8])
        scene = jndmesh.Scene(shading=shading, light=jndmesh.PointLight(position=tuple(position)))
        vertices = np.arange(0, mesh.n_vertices, 5)
        fast = jndmesh.jnd(mesh, scene, vertices=vertices)
        ref = jndmesh.jnd(mesh, scene, vertices=vertices, search="reference")
        np.testing.assert_array_equal(fast.threshold, ref.threshold)
        np.testing.assert_array_equal(fast.deciding_face, ref.deciding_face)
        np.testing.assert_array_equal(fast.decided_by_dark_face, ref.decided_by_dark_face)
        assert np.count_nonzero(~fast.saturated) > len(vertices) // 4
