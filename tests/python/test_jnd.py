"""JND profile, reference search (MODEL_NOTES §7).

The thresholds are checked against an independent evaluation of the detection probability: move the
vertex, rebuild the mesh, re-run the whole per-face analysis from scratch, and combine the affected
faces' probabilities in NumPy. It shares the model with the library, not the search."""

from __future__ import annotations

import re

import numpy as np
import pytest

import jndmesh


def fixed_camera_scene(mesh, **kw) -> jndmesh.Scene:
    """The default scene with the camera pinned where it is fitted to the undisplaced mesh (moving a
    vertex can change the bounding box, which must not move the camera)."""
    return jndmesh.Scene(camera=jndmesh.Camera().fit(mesh), **kw)


def two_ring(mesh, v) -> np.ndarray:
    F = np.asarray(mesh.faces)
    ring = np.unique(F[np.any(F == v, axis=1)])
    return np.flatnonzero(np.isin(F, ring).any(axis=1))


def independent_probability(mesh, scene, base, v, u, t, dark_faces="count") -> float:
    V = np.array(mesh.vertices)
    V[v] += t * u
    moved = jndmesh.analyze(jndmesh.Mesh(V, mesh.faces), scene)
    faces = two_ring(mesh, v)
    c0, r0, f0 = base.contrast[faces], base.regularity[faces], base.frequency[faces]
    c, f = moved.contrast[faces], moved.frequency[faces]
    dc = np.abs(c - c0)
    l = base.global_luminance
    p = np.zeros(len(faces))
    for freq in (f0, f):
        ok = np.isfinite(freq) & (dc > 0)
        T = jndmesh.threshold(c0[ok], freq[ok], l, r0[ok], scene)
        p[ok] = np.maximum(p[ok], jndmesh.detection_probability(dc[ok], T, scene))
    if dark_faces == "ignore":
        p[base.luminance_max[faces] == base.black_luminance] = 0
    return float(p.max(initial=0.0))


@pytest.mark.parametrize("name", ["bimba_2502.ply", "lion_vase_2502.ply"])
@pytest.mark.parametrize("dark_faces", ["count", "ignore"])
def test_threshold_is_where_probability_crosses_tau(real_mesh, name, dark_faces):
    mesh = real_mesh(name)
    scene = fixed_camera_scene(mesh)
    result = jndmesh.jnd(mesh, scene, dark_faces=dark_faces)
    base = jndmesh.analyze(mesh, scene)
    normals = np.asarray(mesh.vertex_normals)
    rng = np.random.default_rng(0)
    candidates = np.flatnonzero(~result.saturated)
    assert len(candidates) > len(mesh.vertices) // 2
    for v in rng.choice(candidates, size=12, replace=False):
        t = result.threshold[v]
        at = independent_probability(mesh, scene, base, v, normals[v], t, dark_faces)
        below = independent_probability(mesh, scene, base, v, normals[v], t * (1 - 1e-4), dark_faces)
        assert at >= 0.95 - 1e-9, (v, t, at)
        assert below < 0.95, (v, t, below)


@pytest.mark.parametrize("scaling", ["with_light", "fixed"])
def test_threshold_crosses_tau_under_a_weak_light(sample_mesh, scaling):
    """The search's black is the analysis's at energy 0.25 too, under both scalings (decision 6): the
    threshold is where the independent probability, dark faces ignored, crosses tau."""
    scene = fixed_camera_scene(sample_mesh, light=jndmesh.DirectionalLight(energy=0.25),
                               display=jndmesh.Display(black_scaling=scaling))
    result = jndmesh.jnd(sample_mesh, scene, dark_faces="ignore")
    base = jndmesh.analyze(sample_mesh, scene)
    assert base.black_luminance == (0.5 if scaling == "with_light" else 2.0)
    normals = np.asarray(sample_mesh.vertex_normals)
    candidates = np.flatnonzero(~result.saturated)
    for v in np.random.default_rng(2).choice(candidates, size=8, replace=False):
        t = result.threshold[v]
        assert independent_probability(sample_mesh, scene, base, v, normals[v], t, "ignore") >= 0.95 - 1e-9
        assert independent_probability(sample_mesh, scene, base, v, normals[v], t * (1 - 1e-4), "ignore") < 0.95


def test_saturated_vertices_never_reach_tau(real_mesh):
    mesh = real_mesh("bimba_2502.ply")
    scene = fixed_camera_scene(mesh)
    result = jndmesh.jnd(mesh, scene)
    base = jndmesh.analyze(mesh, scene)
    saturated = np.flatnonzero(result.saturated)
    assert len(saturated) > 0  # vertices on the unlit back
    np.testing.assert_allclose(result.threshold[saturated], 0.1 * mesh.diagonal, rtol=1e-15)
    assert np.all(result.deciding_face[saturated] == -1)
    normals = np.asarray(mesh.vertex_normals)
    for v in saturated[:5]:
        assert independent_probability(mesh, scene, base, v, normals[v], 0.1 * mesh.diagonal) < 0.95


def test_thresholds_are_positive_finite_and_below_the_cap(sample_mesh):
    r = jndmesh.jnd(sample_mesh)
    assert np.all(np.isfinite(r.threshold))
    assert np.all(r.threshold >= 1e-6 * sample_mesh.diagonal)
    assert np.all(r.threshold <= 0.1 * sample_mesh.diagonal)
    assert r.threshold.base is not None and not r.threshold.flags.writeable


def test_given_directions_and_the_negative_normal(sample_mesh):
    n = np.asarray(sample_mesh.vertex_normals)
    along_normal = jndmesh.jnd(sample_mesh)
    given = jndmesh.jnd(sample_mesh, direction=n * 3.0)  # normalized internally
    np.testing.assert_array_equal(along_normal.threshold, given.threshold)
    inward = jndmesh.jnd(sample_mesh, direction=-n)
    assert not np.array_equal(inward.threshold, along_normal.threshold)  # thresholds along ±n differ


def test_brighter_light_or_display_does_not_raise_thresholds(sample_mesh):
    """With the paper's contrast (no black level) every vertex's threshold falls or stays when the light
    energy or the display's peak luminance grows: the CSF is more sensitive at higher luminance. With the
    default black, which follows the light (decision 6), the same holds for the light's energy, the
    contrasts being the full light's. With the black fixed (MODEL_NOTES §1) it held for 82 % of the lit
    vertices only: a dimmer light raised the relative black level, lowering the base contrast and with it
    the masking threshold (s < 1)."""
    cam = jndmesh.Camera().fit(sample_mesh)
    black0 = jndmesh.Display(black_luminance=0.0)

    def run(energy=1.0, peak=300.0):
        display = jndmesh.Display(black_luminance=0.0, peak_luminance=peak)
        return jndmesh.jnd(sample_mesh, jndmesh.Scene(camera=cam, display=display,
                                                      light=jndmesh.DirectionalLight(energy=energy)))

    def run_default(energy):
        return jndmesh.jnd(sample_mesh, jndmesh.Scene(camera=cam, light=jndmesh.DirectionalLight(energy=energy)))

    assert black0.black_luminance == 0.0
    for dim, bright in ((run(energy=0.3), run(energy=1.0)), (run(peak=100.0), run(peak=300.0)),
                        (run_default(0.3), run_default(1.0))):
        lit = ~dim.saturated & ~bright.saturated
        assert lit.mean() > 0.8
        assert np.all(bright.threshold[lit] <= dim.threshold[lit] * (1 + 1e-9))
        assert np.median(bright.threshold[lit]) < np.median(dim.threshold[lit])


def test_deterministic_across_thread_counts(sample_mesh, restore_threads):
    jndmesh.set_num_threads(1)
    a = jndmesh.jnd(sample_mesh)
    jndmesh.set_num_threads(2)
    b = jndmesh.jnd(sample_mesh)
    np.testing.assert_array_equal(a.threshold, b.threshold)
    np.testing.assert_array_equal(a.deciding_face, b.deciding_face)


def test_progress_and_cancellation(sample_mesh):
    calls = []
    jndmesh.jnd(sample_mesh, progress=lambda done, total: calls.append((done, total)))
    assert calls and calls[-1] == (sample_mesh.n_vertices, sample_mesh.n_vertices)
    assert all(d <= t for d, t in calls)
    with pytest.raises(jndmesh.Cancelled):
        jndmesh.jnd(sample_mesh, progress=lambda done, total: False)

    def interrupt(done, total):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        jndmesh.jnd(sample_mesh, progress=interrupt)


def test_bad_arguments(sample_mesh):
    with pytest.raises(jndmesh.InputError, match="tau"):
        jndmesh.jnd(sample_mesh, tau=1.5)
    with pytest.raises(jndmesh.InputError, match="shape"):
        jndmesh.jnd(sample_mesh, direction=np.zeros((3, 3)))
    with pytest.raises(jndmesh.InputError, match="non-finite"):
        d = np.ones((sample_mesh.n_vertices, 3))
        d[4, 1] = np.nan
        jndmesh.jnd(sample_mesh, direction=d)
    with pytest.raises(jndmesh.InputError, match="dark_faces"):
        jndmesh.jnd(sample_mesh, dark_faces="maybe")
    # A keyword left None keeps the settings' value (JndSettings.replace); any other wrong value is refused,
    # by C++, naming the setting.
    for kw, match in [({"tau": "0.5"}, "tau must be a number"), ({"tau": True}, "tau must be a number"),
                      ({"lights": "band"}, "lights must be None"), ({"search": 3}, "search must be 'fast' or 'reference'"),
                      ({"dark_faces": 1}, "dark_faces must be 'count' or 'ignore'"),
                      ({"unseen_faces": "some"}, "unseen_faces must be 'count' or 'ignore'"),
                      ({"settings": {"tau": 0.5}}, "settings must be a jndmesh.JndSettings"),
                      ({"taux": 0.5}, "unknown setting 'taux'")]:
        with pytest.raises(jndmesh.InputError, match=match):
            jndmesh.jnd(sample_mesh, **kw)


def test_dark_face_share_is_reported(real_mesh):
    mesh = real_mesh("bimba_2502.ply")
    count = jndmesh.jnd(mesh, dark_faces="count")
    ignore = jndmesh.jnd(mesh, dark_faces="ignore")
    assert count.decided_by_dark_face.any()
    assert not ignore.decided_by_dark_face.any()
    # Ignoring dark faces can only remove candidates: thresholds do not fall.
    assert np.all(ignore.threshold >= count.threshold * (1 - 1e-3))


@pytest.mark.parametrize("scale, visible", [(0.5, False), (2.0, True)])
def test_noise_at_half_and_twice_the_jnd(real_mesh, scale, visible):
    """Noise along the normals with random signs, each vertex moved by `scale` times its JND along the
    direction it actually moves (thresholds along -n and +n differ): S < 1 at 0.5x, S > 1 at 2x."""
    mesh = real_mesh("bimba_2502.ply")
    n = np.asarray(mesh.vertex_normals)
    sign = np.random.default_rng(5).choice([-1.0, 1.0], size=mesh.n_vertices)
    direction = sign[:, None] * n
    t = jndmesh.jnd(mesh, direction=direction).threshold
    vis = jndmesh.visibility(mesh, mesh.vertices + (scale * t)[:, None] * direction)
    np.testing.assert_allclose(vis.threshold, t, rtol=1e-12)
    np.testing.assert_allclose(vis.theta, scale, rtol=1e-9)
    assert (vis.score > 1.0) == visible
    assert vis.visible == visible
    # Each vertex moved alone: at half its JND it is (almost always) detected with p < tau, at twice
    # it with p >= tau. "Almost": p need not be monotone in t (MODEL_NOTES §7), so a few vertices
    # already reach tau between scan points below their threshold; measured 0.09 % and 99.9 %.
    ok = ~jndmesh.jnd(mesh, direction=direction).saturated
    detected = np.mean(vis.probability[ok] >= 0.95)
    assert (detected > 0.99) if visible else (detected < 0.01)


def test_visibility_of_an_unchanged_mesh_and_of_a_remeshed_copy(sample_mesh):
    same = jndmesh.visibility(sample_mesh, np.asarray(sample_mesh.vertices))
    assert same.score == 0.0 and np.all(same.theta == 0) and np.all(same.probability == 0)
    # The same surface with other connectivity (every quad split the other way would do; here the
    # mesh itself): closest points are the vertices themselves.
    other = jndmesh.visibility(sample_mesh, jndmesh.Mesh(sample_mesh.vertices, sample_mesh.faces[:, ::-1].copy()))
    assert other.score < 1e-9
    with pytest.raises(jndmesh.InputError, match="shape"):
        jndmesh.visibility(sample_mesh, np.zeros((4, 3)))


def band_reference_angle(mesh, v):
    """The grazing band's reference angle, computed here: the largest angle between v's normal and the
    vertex normals of its two-ring faces (the faces incident to v or to a neighbour)."""
    F = np.asarray(mesh.faces)
    ring = np.unique(F[np.any(F == v, axis=1)])
    faces = F[np.any(np.isin(F, ring), axis=1)]
    N = np.asarray(mesh.vertex_normals)
    return float(np.arccos(np.clip((N[faces.ravel()] @ N[v]).min(), -1, 1)))


def test_light_set_directions(sample_mesh):
    n = np.asarray(sample_mesh.vertex_normals)[17]
    a = band_reference_angle(sample_mesh, 17)
    assert jndmesh._core.band_reference_angle(sample_mesh, 17) == pytest.approx(a, abs=1e-12)
    band = np.asarray(jndmesh._core.light_directions({"type": "band", "n": 16, "lo": 0.8, "hi": 0.85}, n, a))
    polar = np.arccos(np.clip(band @ n, -1, 1))
    phi_max = np.pi / 2 - a
    assert band.shape == (16, 3)
    np.testing.assert_allclose(np.linalg.norm(band, axis=1), 1, atol=1e-15)
    assert np.all(polar >= 0.8 * phi_max - 1e-12) and np.all(polar <= 0.85 * phi_max + 1e-12)
    # Stratified polar angles, golden-angle azimuths: no two lights alike.
    assert len(np.unique(np.round(band, 12), axis=0)) == 16
    hemi = np.asarray(jndmesh._core.light_directions({"type": "hemisphere", "n": 32}, n, a))
    assert np.all(hemi @ n > 0)  # none behind the vertex
    np.testing.assert_array_equal(hemi, jndmesh._core.light_directions({"type": "hemisphere", "n": 32}, n, a))
    # No light of the band reaches the horizon of a two-ring vertex normal (the terminator stays out).
    F = np.asarray(sample_mesh.faces)
    ring = np.unique(F[np.any(F == 17, axis=1)])
    ring2 = np.unique(F[np.any(np.isin(F, ring), axis=1)])
    assert (np.asarray(sample_mesh.vertex_normals)[ring2] @ band.T).min() > 0
    # Odd in the normal: the set around -n is exactly the negated set (for both kinds).
    for kind in ({"type": "band", "n": 16, "lo": 0.8, "hi": 0.85}, {"type": "hemisphere", "n": 32}):
        np.testing.assert_array_equal(-np.asarray(jndmesh._core.light_directions(kind, n, a)),
                                      jndmesh._core.light_directions(kind, -n, a))


def two_ring_vertices(mesh, v):
    F = np.asarray(mesh.faces)
    ring = np.unique(F[np.any(F == v, axis=1)])
    return np.unique(F[np.any(np.isin(F, ring), axis=1)])


def test_band_axis_is_the_smallest_cone_where_the_normals_band_is_empty(real_mesh):
    """Where the two-ring's normals spread a right angle or more from the vertex normal, the band around it
    is empty; band_axis then gives the axis of the smallest cone holding them, checked against a brute-force
    search over 200,000 directions, and a band around it keeps every two-ring normal lit. Elsewhere it is
    the normal and band_reference_angle, exactly; a reversed winding negates it, exactly."""
    mesh = real_mesh("lion_vase_2502.ply")
    N = np.asarray(mesh.vertex_normals)
    # Each face's first corner kept, so that the face normals negate exactly (faces[:, ::-1] rounds them).
    reversed_mesh = jndmesh.Mesh(mesh.vertices, np.asarray(mesh.faces)[:, [0, 2, 1]].copy())
    ref = np.array([jndmesh._core.band_reference_angle(mesh, v) for v in range(mesh.n_vertices)])
    empty = np.flatnonzero(ref >= np.pi / 2)
    assert len(empty) > 500  # 29 % of this coarse mesh's vertices
    for v in np.flatnonzero(ref < np.pi / 2)[::97]:
        axis, angle = jndmesh._core.band_axis(mesh, int(v))
        np.testing.assert_array_equal(axis, N[v])
        assert angle == ref[v] == pytest.approx(band_reference_angle(mesh, v), abs=1e-12)
    k = 200_000  # a spherical Fibonacci set of candidate axes, about 0.008 rad apart
    i = np.arange(k) + 0.5
    z = 1 - 2 * i / k
    candidates = np.column_stack([np.sqrt(1 - z**2) * np.cos(np.pi * (3 - np.sqrt(5)) * i),
                                  np.sqrt(1 - z**2) * np.sin(np.pi * (3 - np.sqrt(5)) * i), z])
    found = 0
    for v in empty[:: len(empty) // 25]:
        axis, angle = jndmesh._core.band_axis(mesh, int(v))
        P = N[two_ring_vertices(mesh, v)]
        best = float(np.arccos(np.clip((candidates @ P.T).min(axis=1).max(), -1, 1)))
        back, back_angle = jndmesh._core.band_axis(reversed_mesh, int(v))
        np.testing.assert_array_equal(back, -axis)
        assert back_angle == angle
        if angle >= np.pi / 2:  # no cone below a right angle: the normal, as before
            assert best > np.pi / 2 - 0.01
            np.testing.assert_array_equal(axis, N[v])
            assert angle == ref[v]
            continue
        found += 1
        assert np.linalg.norm(axis) == pytest.approx(1, abs=1e-12)
        assert angle == pytest.approx(np.arccos(np.clip((P @ axis).min(), -1, 1)), abs=1e-12)
        # The smallest cone: no sampled axis does better, and it is no wider than the sampled best plus the
        # sampling's spacing.
        assert best - 0.01 <= angle <= best + 1e-9
        band = np.asarray(jndmesh._core.light_directions({"type": "band", "n": 16, "lo": 0.8, "hi": 0.85}, axis, angle))
        assert (P @ band.T).min() > 0  # the terminator stays out of the two-ring
        assert (band @ N[v]).min() > 0  # and no light is behind the vertex
    assert found >= 20


@pytest.mark.parametrize("lights", [jndmesh.GrazingBandLights(n=4), jndmesh.HemisphereLights(n=4)])
def test_light_independent_threshold_is_the_minimum_over_fixed_lights(sample_mesh, lights):
    """Each light of a vertex's set, run as the scene's fixed light over the whole mesh (global
    analysis and regularity), gives that light's threshold; the light set returns their minimum and its
    index (a grazing band: then its refinement lights around the best, counted where strictly lower,
    index n + k). This checks the local per-light contrast and regularity against the global ones."""
    cam = jndmesh.Camera().fit(sample_mesh)
    result = jndmesh.jnd(sample_mesh, jndmesh.Scene(camera=cam), lights=lights)
    n = np.asarray(sample_mesh.vertex_normals)

    def fixed(l):
        scene = jndmesh.Scene(camera=cam, light=jndmesh.DirectionalLight(direction=tuple(l)))
        return jndmesh.jnd(sample_mesh, scene).threshold[v]

    # Vertex 54's two-ring normals spread past a right angle: its band is built around band_axis.
    for v in (11, 54, 1200, 2501):
        band = isinstance(lights, jndmesh.GrazingBandLights)
        axis, angle = jndmesh._core.band_axis(sample_mesh, v) if band else (n[v], 0.0)
        assert not band or (v == 54) == (not np.array_equal(axis, n[v]))
        dirs = np.asarray(jndmesh._core.light_directions(lights.to_dict(), axis, angle))
        per_light = np.array([fixed(l) for l in dirs])
        best = int(np.argmin(per_light))
        if band:
            extra = np.asarray(jndmesh._core.refinement_directions(axis, dirs[best], len(dirs), lights.refine))
            assert len(extra) == lights.refine
            # rotations of the best light about the band's axis: the same polar angle, new azimuths
            np.testing.assert_allclose(extra @ axis, dirs[best] @ axis, atol=1e-12)
            refined = np.array([fixed(l) for l in extra])
            if refined.min() < per_light[best]:
                best = len(dirs) + int(np.argmin(refined))
            dirs = np.concatenate([dirs, extra])
            per_light = np.concatenate([per_light, refined])
        assert result.threshold[v] == pytest.approx(per_light[best], rel=1e-9)
        assert result.light_index[v] == best
        # And independently of the search code: p crosses tau at the threshold under that light.
        scene = jndmesh.Scene(camera=cam, light=jndmesh.DirectionalLight(direction=tuple(dirs[result.light_index[v]])))
        base = jndmesh.analyze(sample_mesh, scene)
        t = result.threshold[v]
        assert independent_probability(sample_mesh, scene, base, v, n[v], t) >= 0.95 - 1e-9
        assert independent_probability(sample_mesh, scene, base, v, n[v], t * (1 - 1e-4)) < 0.95


def test_light_set_is_deterministic_across_thread_counts(sample_mesh, restore_threads):
    jndmesh.set_num_threads(1)
    a = jndmesh.jnd(sample_mesh, lights=jndmesh.GrazingBandLights(n=3))
    jndmesh.set_num_threads(2)
    b = jndmesh.jnd(sample_mesh, lights=jndmesh.GrazingBandLights(n=3))
    np.testing.assert_array_equal(a.threshold, b.threshold)
    np.testing.assert_array_equal(a.light_index, b.light_index)
    with pytest.raises(jndmesh.InputError, match="GrazingBandLights"):
        jndmesh.jnd(sample_mesh, lights=jndmesh.GrazingBandLights(n=0))


def independent_probability_flat(mesh, scene, base, v, u, t) -> float:
    """The flat model's p for moving v: re-analyze the displaced mesh per edge (same connectivity, so
    the same edge order) and combine the edges of v's incident faces."""
    V = np.array(mesh.vertices)
    V[v] += t * u
    moved = jndmesh.analyze(jndmesh.Mesh(V, mesh.faces), scene)
    F = np.asarray(mesh.faces)
    incident = np.flatnonzero(np.any(F == v, axis=1))
    edges = np.flatnonzero(np.isin(np.asarray(base.faces), incident).any(axis=1))
    c0, f0 = base.contrast[edges], base.frequency[edges]
    c, f = moved.contrast[edges], moved.frequency[edges]
    dc = np.abs(c - c0)
    p = np.zeros(len(edges))
    for freq in (f0, f):
        ok = np.isfinite(freq) & (dc > 0)
        T = jndmesh._core.threshold_flat(c0[ok], freq[ok], scene.to_dict())
        p[ok] = np.maximum(p[ok], jndmesh.detection_probability(dc[ok], T, scene))
    return float(p.max(initial=0.0))


def test_flat_shaded_jnd_crosses_tau_at_its_threshold(real_mesh):
    mesh = real_mesh("bimba_2502.ply")
    cam = jndmesh.Camera().fit(mesh)
    scene = jndmesh.Scene(camera=cam, shading="flat")
    result = jndmesh.jnd(mesh, scene)
    base = jndmesh.analyze(mesh, scene)
    n = np.asarray(mesh.vertex_normals)
    rng = np.random.default_rng(2)
    for v in rng.choice(np.flatnonzero(~result.saturated), size=12, replace=False):
        t = result.threshold[v]
        assert independent_probability_flat(mesh, scene, base, v, n[v], t) >= 0.95 - 1e-9
        assert independent_probability_flat(mesh, scene, base, v, n[v], t * (1 - 1e-4)) < 0.95
    # Light-independent flat thresholds are at most the front light's.
    band = jndmesh.jnd(mesh, scene, lights=jndmesh.GrazingBandLights(n=4))
    assert np.median(band.threshold) < np.median(result.threshold)


def _mean_edge_length(mesh) -> np.ndarray:
    F, V = np.asarray(mesh.faces), np.asarray(mesh.vertices)
    E = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    L = np.linalg.norm(V[E[:, 0]] - V[E[:, 1]], axis=1)
    total, count = np.zeros(mesh.n_vertices), np.zeros(mesh.n_vertices)
    for k in range(2):
        np.add.at(total, E[:, k], L)
        np.add.at(count, E[:, k], 1)
    return total / np.maximum(count, 1)


@pytest.mark.parametrize("name", ["bimba_8857.ply", "lion_vase_2502.ply"])
def test_irregular_regions_have_larger_thresholds(real_mesh, name):
    """Masking (Eq. 13): the most irregular tenth of the vertices (by the mean regularity r of their faces)
    has a larger mean threshold, relative to the local edge length, than the most regular tenth. Measured
    with the light-independent threshold (16 band lights): under the fixed front light the shading
    geometry dominates instead (faces turned to the light change their cosine only at second order, so
    the smooth, regular regions facing it have the largest thresholds)."""
    mesh = real_mesh(name)
    scene = jndmesh.Scene()
    r = jndmesh.analyze(mesh, scene).regularity
    F = np.asarray(mesh.faces)
    total, count = np.zeros(mesh.n_vertices), np.zeros(mesh.n_vertices)
    for k in range(3):
        np.add.at(total, F[:, k], r)
        np.add.at(count, F[:, k], 1)
    vertex_r = total / np.maximum(count, 1)
    result = jndmesh.jnd(mesh, scene, lights=jndmesh.GrazingBandLights(n=16))
    edge = _mean_edge_length(mesh)
    ok = ~result.saturated & (edge > 0)
    rel = result.threshold[ok] / edge[ok]
    order = np.argsort(vertex_r[ok])
    tenth = len(order) // 10
    regular, irregular = rel[order[:tenth]].mean(), rel[order[-tenth:]].mean()
    assert irregular > 1.1 * regular, (regular, irregular)


@pytest.mark.parametrize("name", ["bimba_8857.ply", "lion_vase_2502.ply"])
def test_viewing_distance_changes_thresholds_as_the_csf_predicts(real_mesh, name):
    """Doubling the viewing distance doubles every pattern's frequency; a vertex's threshold then moves by
    the ratio of its deciding face's thresholds T(c0, f, l, r0) (Eq. 14) at the two distances, to first
    order in the displacement."""
    mesh = real_mesh(name)
    near, far = jndmesh.Scene(), jndmesh.Scene(viewer=jndmesh.Viewer(distance_cm=100))
    a1, a2 = jndmesh.analyze(mesh, near), jndmesh.analyze(mesh, far)
    r1, r2 = jndmesh.jnd(mesh, near), jndmesh.jnd(mesh, far)
    same = ~r1.saturated & ~r2.saturated & (r1.deciding_face == r2.deciding_face) & (r1.deciding_face >= 0)
    g = r1.deciding_face[same]
    predicted = a2.contrast_threshold[g] / a1.contrast_threshold[g]
    measured = r2.threshold[same] / r1.threshold[same]
    fin = np.isfinite(predicted)
    assert fin.sum() > 0.3 * mesh.n_vertices
    q = measured[fin] / predicted[fin]
    assert abs(np.median(q) - 1) < 0.03, np.percentile(q, [10, 50, 90])
    moved = np.abs(np.log(predicted[fin])) > 0.02
    assert np.mean(np.sign(np.log(measured[fin][moved])) == np.sign(np.log(predicted[fin][moved]))) > 0.9


@pytest.mark.parametrize("lights", [None, jndmesh.GrazingBandLights(n=8)])
def test_listed_vertices_get_the_whole_profiles_thresholds(real_mesh, lights):
    mesh = real_mesh("bimba_2502.ply")
    rng = np.random.default_rng(3)
    u = rng.normal(size=(mesh.n_vertices, 3))  # per-vertex directions are still indexed by mesh vertex
    full = jndmesh.jnd(mesh, direction=u, lights=lights)
    idx = np.concatenate([rng.choice(mesh.n_vertices, 40, replace=False), [7, 7], [mesh.n_vertices - 1]])
    part = jndmesh.jnd(mesh, direction=u, lights=lights, vertices=idx)
    assert len(part.threshold) == len(idx)
    np.testing.assert_array_equal(part.threshold, np.asarray(full.threshold)[idx])
    np.testing.assert_array_equal(part.light_index, np.asarray(full.light_index)[idx])
    np.testing.assert_array_equal(part.deciding_face, np.asarray(full.deciding_face)[idx])
    np.testing.assert_array_equal(part.saturated, np.asarray(full.saturated)[idx])
    assert len(jndmesh.jnd(mesh, vertices=np.zeros(0, dtype=np.int64)).threshold) == 0


def test_listed_vertices_are_checked(sample_mesh):
    n = sample_mesh.n_vertices
    for bad, says in [([0, n], f"vertices[1] = {n}"), ([-1], "vertices[0] = -1"), ([[0, 1]], "1-D"),
                      ([0.0, 1.0], "integer"), ([2**40], "is not a vertex index")]:
        with pytest.raises(jndmesh.InputError, match=re.escape(says)):
            jndmesh.jnd(sample_mesh, vertices=np.array(bad))


@pytest.mark.parametrize("lights", [None, jndmesh.GrazingBandLights(n=8), jndmesh.HemisphereLights(n=6)])
def test_several_direction_fields_at_once_equal_one_call_each(real_mesh, lights):
    mesh = real_mesh("bimba_2502.ply")
    rng = np.random.default_rng(5)
    fields = [rng.normal(size=(mesh.n_vertices, 3)), "normal", -np.asarray(mesh.vertex_normals)]
    many = jndmesh.jnd_many(mesh, directions=fields, lights=lights)
    assert len(many) == 3
    for field, r in zip(fields, many):
        one = jndmesh.jnd(mesh, direction=field, lights=lights)
        np.testing.assert_array_equal(r.threshold, one.threshold)
        np.testing.assert_array_equal(r.light_index, one.light_index)
        np.testing.assert_array_equal(r.deciding_face, one.deciding_face)
        np.testing.assert_array_equal(r.decided_by_dark_face, one.decided_by_dark_face)
    idx = np.array([3, 2501, 3])
    part = jndmesh.jnd_many(mesh, directions=fields[:2], lights=lights, vertices=idx)
    np.testing.assert_array_equal(part[0].threshold, np.asarray(many[0].threshold)[idx])
    with pytest.raises(jndmesh.InputError, match="at least one"):
        jndmesh.jnd_many(mesh, directions=[])
    with pytest.raises(jndmesh.InputError, match="shape"):
        jndmesh.jnd_many(mesh, directions=["normal", np.zeros((3, 3))])


def test_search_grid_defaults_come_from_cpp_and_are_the_model_notes(sample_mesh):
    # MODEL_NOTES §7: scan from 1e-6 D, saturate at 0.1 D, bisect to 1e-4 of the bracket's upper end.
    d = jndmesh.jnd_defaults
    assert dict(d) == dict(jndmesh._core.jnd_defaults)
    assert (d["tau"], d["scan_start"], d["scan_end"], d["bisection_tolerance"]) == (0.95, 1e-6, 0.1, 1e-4)
    default = jndmesh.jnd(sample_mesh)
    given = jndmesh.jnd(sample_mesh, scan_start=1e-6, scan_end=0.1, bisection_tolerance=1e-4)
    np.testing.assert_array_equal(given.threshold, default.threshold)


@pytest.mark.parametrize("search", ["fast", "reference"])
@pytest.mark.parametrize("lights", [None, jndmesh.GrazingBandLights(n=8, refine=0)])
def test_coarser_bisection_stops_on_the_same_path(sample_mesh, search, lights):
    # The bisection visits the same midpoints whatever its tolerance, and only the upper end is
    # returned: a coarser one stops earlier on the same path, so its thresholds are at least the
    # default's and less than 1 / (1 - tol) above them (exactly, both searches). Without refinement:
    # a band's refinement lights surround its best light, which a coarser bracket may pick otherwise.
    tol = 1e-2
    fine = jndmesh.jnd(sample_mesh, lights=lights, search=search)
    coarse = jndmesh.jnd(sample_mesh, lights=lights, search=search, bisection_tolerance=tol)
    lit = ~fine.saturated
    assert lit.sum() > sample_mesh.n_vertices // 2
    np.testing.assert_array_equal(coarse.saturated, fine.saturated)
    assert np.all(coarse.threshold[lit] >= fine.threshold[lit])
    assert np.all(coarse.threshold[lit] * (1 - tol) < fine.threshold[lit])
    assert np.median(coarse.threshold[lit] / fine.threshold[lit]) > 1 + tol / 10  # it did stop earlier
    if search == "fast":
        # The two searches agree to rounding, except where a midpoint's p is within rounding of tau: the
        # two then go on in adjacent halves, both ending near that midpoint, within the tolerance.
        reference = jndmesh.jnd(sample_mesh, lights=lights, search="reference", bisection_tolerance=tol)
        rel = np.abs(coarse.threshold / reference.threshold - 1)
        assert np.mean(rel < 1e-9) > 0.99
        assert rel.max() < tol


def test_scan_end_is_the_saturation_cap(sample_mesh):
    D = sample_mesh.diagonal
    full = jndmesh.jnd(sample_mesh)
    cap = float(np.quantile(full.threshold[~full.saturated], 0.5)) / D
    capped = jndmesh.jnd(sample_mesh, scan_end=cap)
    # Below the cap nothing changes; above it every vertex saturates at the cap itself (the scan's
    # last point is the cap, so a threshold between the last doubling and the cap is found again).
    below = full.threshold < 0.5 * cap * D
    assert below.sum() > 0.2 * sample_mesh.n_vertices
    np.testing.assert_array_equal(capped.threshold[below], full.threshold[below])
    assert np.all(capped.threshold <= cap * D * (1 + 1e-12))
    np.testing.assert_allclose(capped.threshold[capped.saturated], cap * D, rtol=1e-12)
    assert np.all(capped.saturated[full.threshold > cap * D])


@pytest.mark.parametrize("kw, match", [
    ({"scan_start": 0.0}, "scan_start"),
    ({"scan_start": 0.2}, "scan_start"),
    ({"scan_end": 1e-7}, "scan_start < scan_end"),
    ({"bisection_tolerance": 1e-13}, "bisection_tolerance"),
    ({"bisection_tolerance": 1.0}, "bisection_tolerance"),
    ({"bisection_tolerance": float("nan")}, "bisection_tolerance"),
    ({"scan_end": float("inf")}, "scan_end <= 1"),
    ({"scan_end": 1e308}, "scan_end <= 1"),
    ({"scan_end": 10.0}, "scan_end = 10"),
    ({"scan_start": 10**400}, "scan_start must be a finite number"),
    ({"scan_end": "far"}, "scan_end must be a number"),
    ({"scan_start": True}, "scan_start must be a number"),
])
def test_bad_search_grid(sample_mesh, kw, match):
    with pytest.raises(jndmesh.InputError, match=match):
        jndmesh.jnd(sample_mesh, **kw)


def test_first_scan_point_that_underflows_is_refused(sample_mesh):
    # scan_start D rounding to 0 would make every doubling 0 (a scan that never ends).
    small = jndmesh.Mesh(np.asarray(sample_mesh.vertices) * 1e-3, sample_mesh.faces)
    for search in ("fast", "reference"):
        with pytest.raises(jndmesh.InputError, match="first scan point"):
            jndmesh.jnd(small, scan_start=5e-324, search=search)


def test_settings_dict_of_the_compiled_module_is_checked(sample_mesh):
    with pytest.raises(jndmesh.InputError, match="settings must be a dict"):
        jndmesh._core.jnd(sample_mesh, settings=[1])
    with pytest.raises(jndmesh.InputError, match="unknown setting 'scan_stat'"):
        jndmesh._core.jnd(sample_mesh, settings={"scan_stat": 5.0})
    with pytest.raises(jndmesh.InputError, match="bisection_tolerance must be a number"):
        jndmesh._core.jnd(sample_mesh, settings={"bisection_tolerance": "fine"})
    with pytest.raises(jndmesh.InputError, match="scan_start must be a finite number"):
        jndmesh._core.jnd(sample_mesh, settings={"scan_start": 10**400})


@pytest.mark.parametrize("lights", [None, jndmesh.GrazingBandLights(n=8)])
def test_a_coarse_scan_start_is_searched_alike_by_both_searches(sample_mesh, lights):
    # From 1e-3 D many vertices already reach tau at the first point (threshold t_0) and the others bisect
    # brackets of another grid: the fast search still returns the reference's thresholds.
    fast = jndmesh.jnd(sample_mesh, lights=lights, scan_start=1e-3)
    reference = jndmesh.jnd(sample_mesh, lights=lights, scan_start=1e-3, search="reference")
    t0 = 1e-3 * sample_mesh.diagonal
    assert 0.05 < np.mean(np.isclose(fast.threshold, t0, rtol=1e-12)) < 0.95
    rel = np.abs(fast.threshold / reference.threshold - 1)
    assert np.mean(rel < 1e-9) > 0.99 and rel.max() < 1e-3
    default = jndmesh.jnd(sample_mesh, lights=lights)
    assert np.all(fast.threshold >= t0 * (1 - 1e-12))
    assert np.mean(fast.threshold != default.threshold) > 0.5


def test_several_fields_with_a_grid_equal_one_call_each(real_mesh):
    mesh = real_mesh("bimba_2502.ply")
    grid = {"scan_start": 3e-5, "scan_end": 0.02, "bisection_tolerance": 3e-3}
    band = jndmesh.GrazingBandLights(n=8)
    random = np.random.default_rng(1).normal(size=(mesh.n_vertices, 3))
    many = jndmesh.jnd_many(mesh, directions=["normal", random], lights=band, **grid)
    for field, r in zip(["normal", random], many):
        one = jndmesh.jnd(mesh, direction=field, lights=band, **grid)
        np.testing.assert_array_equal(r.threshold, one.threshold)
        np.testing.assert_array_equal(r.light_index, one.light_index)
    assert np.all(many[0].threshold <= 0.02 * mesh.diagonal * (1 + 1e-12))
