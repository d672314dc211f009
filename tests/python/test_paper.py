"""Agreement with the paper's published results (issue #19; docs/validation.md, docs/model.md
"Agreement with the paper"), and the readings that settle it: faces the camera does not see, the
grazing band's reference angle, the light set's independence of the winding.

The reproduced figures are pinned: a change that moves one of them fails here and has to say why in
docs/model.md. Fig. 10's rows run in full (the scene's light: about 15 s); the ablation's
light-set rows (minutes) are in `python -m validation` only."""

from __future__ import annotations

import sys

import numpy as np
import pytest
import trimesh

import jndmesh
from conftest import REPO, real_mesh_path

sys.path.insert(0, str(REPO))
from validation import fig10_quantization as fig10  # noqa: E402
from validation import paper  # noqa: E402


@pytest.fixture(scope="module")
def shared_meshes():
    for name in paper.MODELS.values():
        real_mesh_path(f"{name}.ply")  # skips (fails under CI) when the shared meshes are missing


# --------------------------------------------------------------------------------------------------
# faces the camera does not see (unseen_faces)
# --------------------------------------------------------------------------------------------------


def test_camera_facing_faces_is_the_back_face_test(real_mesh):
    mesh = real_mesh("bimba_2502.ply")
    cam = np.asarray(jndmesh._core.view_geometry(mesh)["camera_position"])
    V, F = np.asarray(mesh.vertices), np.asarray(mesh.faces)
    n = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    expected = np.einsum("ij,ij->i", cam - V[F].mean(axis=1), n) > 0
    seen = jndmesh._core.camera_facing_faces(mesh)
    assert seen.dtype == bool and np.array_equal(seen, expected)
    assert 0.3 < seen.mean() < 0.7  # about half of a closed-ish mesh faces the camera


def icosphere(levels: int = 3):
    t = (1 + 5**0.5) / 2
    V = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t), (0, 1, -t),
         (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    F = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2), (10, 7, 6),
         (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10),
         (8, 6, 7), (9, 8, 1)]
    V = [np.array(v, float) / np.linalg.norm(v) for v in V]
    for _ in range(levels):
        mid, out = {}, []

        def m(a, b):
            key = (min(a, b), max(a, b))
            if key not in mid:
                p = V[a] + V[b]
                V.append(p / np.linalg.norm(p))
                mid[key] = len(V) - 1
            return mid[key]

        for a, b, c in F:
            ab, bc, ca = m(a, b), m(b, c), m(c, a)
            out += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        F = out
    return np.array(V), np.array(F, dtype=np.int32)


def test_unseen_faces_on_a_sphere():
    """A sphere seen from +z under the front light: with unseen faces ignored, a vertex whose two-ring
    lies wholly behind the silhouette has nothing to show (saturated at 0.1 D); one whose two-ring is
    wholly in front keeps exactly the threshold it has when every face counts."""
    V, F = icosphere(3)
    mesh = jndmesh.Mesh(V, F)
    every = jndmesh.jnd(mesh)
    seen_only = jndmesh.jnd(mesh, unseen_faces="ignore")
    seen = jndmesh._core.camera_facing_faces(mesh)
    ring2 = [np.unique(np.flatnonzero(np.isin(F, np.unique(F[np.any(F == v, axis=1)])).reshape(F.shape).any(axis=1)))
             for v in range(len(V))]
    hidden = np.array([not seen[r].any() for r in ring2])
    front = np.array([seen[r].all() for r in ring2])
    assert hidden.sum() > 100 and front.sum() > 100
    assert np.all(np.asarray(seen_only.saturated)[hidden] == 1)
    np.testing.assert_allclose(np.asarray(seen_only.threshold)[hidden], 0.1 * mesh.diagonal, rtol=1e-12)
    np.testing.assert_array_equal(np.asarray(seen_only.threshold)[front], np.asarray(every.threshold)[front])
    # The unseen back is not hidden when every face counts: the front light's terminator decides there.
    assert np.asarray(every.saturated)[hidden].mean() < 0.5


@pytest.mark.parametrize("shading", ["smooth", "flat", "cell"])
def test_unseen_faces_fast_search_equals_reference(real_mesh, shading):
    mesh = real_mesh("bimba_2502.ply")
    scene = jndmesh.Scene(shading=shading)
    fast = jndmesh.jnd(mesh, scene, unseen_faces="ignore")
    ref = jndmesh.jnd(mesh, scene, unseen_faces="ignore", search="reference")
    rel = np.abs(np.asarray(fast.threshold) / np.asarray(ref.threshold) - 1)
    assert rel.max() <= 0.01 and np.count_nonzero(rel > 1e-6) <= max(2, mesh.n_vertices // 1000)
    np.testing.assert_array_equal(fast.saturated, ref.saturated)
    assert np.asarray(fast.saturated).mean() > 0.2  # the unseen back


def test_unseen_faces_fast_search_equals_reference_under_a_light_set(real_mesh):
    mesh = real_mesh("sample")
    lights = jndmesh.GrazingBandLights(n=4)
    fast = jndmesh.jnd(mesh, lights=lights, unseen_faces="ignore")
    ref = jndmesh.jnd(mesh, lights=lights, unseen_faces="ignore", search="reference")
    # As test_jnd_fast: within 1 % everywhere, to rounding nearly everywhere (6 of 2,930 vertices differ
    # by one bisection step, 1e-4, as 1 does with every face counted and no refinement).
    rel = np.abs(np.asarray(fast.threshold) / np.asarray(ref.threshold) - 1)
    assert rel.max() <= 0.01 and np.count_nonzero(rel > 1e-6) <= mesh.n_vertices // 250
    assert np.mean(np.asarray(fast.light_index) == np.asarray(ref.light_index)) >= 0.99
    np.testing.assert_array_equal(fast.saturated, ref.saturated)


def test_unseen_faces_is_checked(sample_mesh):
    with pytest.raises(jndmesh.InputError, match="unseen_faces"):
        jndmesh.jnd(sample_mesh, unseen_faces="hidden")
    with pytest.raises(jndmesh.InputError, match="unseen_faces"):
        jndmesh.jnd(sample_mesh, unseen_faces=1)


def test_visibility_and_quantization_pass_unseen_faces(sample_mesh):
    V = np.asarray(sample_mesh.vertices)
    grid = jndmesh.quantization_grid(sample_mesh)
    q = grid.quantize(V, 9)
    counted = jndmesh.visibility(sample_mesh, q, unseen_faces="count", probabilities=False).score
    ignored = jndmesh.visibility(sample_mesh, q, unseen_faces="ignore", probabilities=False).score
    assert ignored < counted  # the back's thresholds grow to 0.1 D
    s9 = jndmesh.select_quantization(sample_mesh, bits=[9]).scores[9]
    assert s9 == pytest.approx(ignored, rel=1e-12)  # the application's default: unseen faces ignored


# --------------------------------------------------------------------------------------------------
# the light-independent JND: winding and convergence
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("lights", [jndmesh.GrazingBandLights(n=16), jndmesh.HemisphereLights(n=16)])
def test_light_set_thresholds_do_not_depend_on_the_winding(real_mesh, lights):
    """Reversing every face's winding flips every normal; the light set around -n is the exact
    negation of the set around n, and Lambert's max(0, n · l) is unchanged when both flip."""
    mesh = real_mesh("bimba_2502.ply")
    F = np.asarray(mesh.faces)
    flipped = jndmesh.Mesh(np.asarray(mesh.vertices), F[:, [0, 2, 1]].copy())
    np.testing.assert_array_equal(-np.asarray(flipped.vertex_normals), mesh.vertex_normals)
    u = np.asarray(mesh.vertex_normals)  # the same physical direction for both (the default flips with n)
    a = jndmesh.jnd(mesh, lights=lights, direction=u)
    for G in (F[:, [0, 2, 1]], F[:, ::-1]):
        b = jndmesh.jnd(jndmesh.Mesh(np.asarray(mesh.vertices), G.copy()), lights=lights, direction=u)
        # The same thresholds, but for the rounding of sums over a face's corners taken in another order,
        # which moves a handful of vertices by one bisection step (1e-4).
        rel = np.abs(np.asarray(b.threshold) / np.asarray(a.threshold) - 1)
        assert rel.max() <= 2e-4 and np.count_nonzero(rel > 1e-9) <= mesh.n_vertices // 100
        assert np.mean(np.asarray(a.light_index) == np.asarray(b.light_index)) >= 0.99
    # Before the tangent frame was made odd in the normal, the azimuths moved with the winding.


@pytest.mark.parametrize("name,most", [("lion_vase_2502.ply", 0.05), ("bimba_2502.ply", 0.05)])
def test_light_independent_median_converges(real_mesh, name, most):
    """From 64 to 256 grazing-band lights the median threshold falls by 4.6 % (lion_vase_2502) and
    4.3 % (bimba_2502) with the refinement lights and the empty bands built around band_axis (2.3 % and
    3.9 % with those bands the headlight, 3.7 % and 6.0 % without refinement); with the band's reference
    angle of MODEL_NOTES (the mean angle to the incident face normals) it fell by 27 % and 31 %, and
    its 1st percentile by a factor of 3 to 4 (the terminator inside the two-ring)."""
    mesh = real_mesh(name)
    t64 = np.asarray(jndmesh.jnd(mesh, lights=jndmesh.GrazingBandLights(n=64)).threshold)
    t256 = np.asarray(jndmesh.jnd(mesh, lights=jndmesh.GrazingBandLights(n=256)).threshold)
    drop = 1 - np.median(t256) / np.median(t64)
    assert 0 <= drop < most
    assert np.percentile(t256, 1) > 0.8 * np.percentile(t64, 1)


def test_knife_edge_window_from_the_masking_slopes_cusp(real_mesh):
    """One of the band's dips, measured (docs/model.md, decision 4): lion_vase_2502's vertex 1452 has a
    threshold 3.5 times lower for lights in a 0.28° window of azimuth than on either side, because there
    face 2389's regularity residual crosses zero and s(r) - gamma grows as r^0.28. Holding s(r) at
    Fig. 8's most regular stimulus (Masking.min_regularity = e^-10) closes the window."""
    mesh, v = real_mesh("lion_vase_2502.ply"), 1452
    axis, angle = (np.asarray(x) for x in jndmesh._core.band_axis(mesh, v))
    l0 = np.asarray(jndmesh._core.light_directions({"type": "band", "n": 1, "lo": 0.825, "hi": 0.825}, axis, angle))[0]

    def threshold(degrees, **masking):
        turned = trimesh.transformations.rotation_matrix(np.radians(degrees), axis)[:3, :3] @ l0
        light = jndmesh.DirectionalLight(direction=tuple(turned))
        scene = jndmesh.Scene(light=light, masking=jndmesh.Masking(**masking))
        return float(jndmesh.jnd(mesh, scene, vertices=np.array([v])).threshold[0])

    inside, before, after = threshold(85.89), threshold(85.5), threshold(86.3)
    assert inside == pytest.approx(4.32e-3, rel=0.02)
    assert before == pytest.approx(1.51e-2, rel=0.03) and after == pytest.approx(1.51e-2, rel=0.03)
    held = dict(min_regularity=np.exp(-10))
    assert before < threshold(85.89, **held) < after  # the window closed: between its neighbours
    assert threshold(85.5, **held) == before and threshold(86.3, **held) == after  # which do not move


# --------------------------------------------------------------------------------------------------
# the reproduced figures (validation/)
# --------------------------------------------------------------------------------------------------

#: Fig. 10a / 10c under the defaults (docs/validation.md), in fig10.ROWS order.
PINNED_LEVELS = [8, 10, 12, 10, 10, 11, 11, 10]


@pytest.fixture(scope="module")
def fig10_rows(shared_meshes):
    return fig10.rows()


def test_fig10_levels_are_pinned(fig10_rows):
    assert [r.bits for r in fig10_rows] == PINNED_LEVELS


def test_fig10_within_one_bit_of_the_paper(fig10_rows):
    """Every row but Lion within one bit of the paper; Lion's shared mesh has 2,502 vertices, fewer
    than the paper's model (docs/model.md), and comes out two bits coarser."""
    for r in fig10_rows:
        if r.label == "lion":
            assert r.bits == r.paper - 2
        else:
            assert abs(r.bits - r.paper) <= 1, r


def test_fig10_effects_go_the_paper_s_way(fig10_rows):
    by = {r.label: r.bits for r in fig10_rows}
    high = by["feline"]
    assert high - by["feline, 1/4 of the faces"] >= 2 and high - by["feline, 1/10 of the faces"] >= 2
    assert high - by["feline, far (viewer at 100 cm)"] == 1  # the paper's "about one" for both
    assert high - by["feline, low light (energy 0.25)"] == 1
    assert by["lion"] < by["rabbit"] < by["feline"]  # the paper's order: 10 < 11 < 12


def test_the_optimum_sits_on_s_equal_one(fig10_rows):
    for r in fig10_rows:
        assert r.scores[r.bits] <= 1.0 and r.scores[r.bits - 1] > 1.0


@pytest.mark.parametrize("label,name,distance,energy", [(r[0], r[2], r[3], r[4]) for r in fig10.ROWS
                                                        if r[2] in ("lion_vase_2502", "feline_49864/4", "feline_49864/10")]
                         + [(m, m, None, None) for m in fig10.OTHER_MESHES[:5]])
def test_s_falls_as_bits_grow(shared_meshes, label, name, distance, energy):
    """S (Eq. 19) strictly decreasing from 6 to 16 bits (the defaults; v0.1's scene light gave
    S(9) = 3.8 < S(10) = 7.0 on feline 1/10). The three faster rows and the five smaller other shared
    meshes here; every row and every shared mesh in docs/validation.md."""
    s = list(fig10.score_curve(name, range(6, 17), distance_cm=distance, energy=energy).values())
    assert all(a > b for a, b in zip(s, s[1:])), s


def test_ablation_rows_on_the_scene_light(shared_meshes):
    """Two readings of the ablation, each one change from the defaults, pinned (docs/validation.md)."""
    which = ["rabbit", "feline", "feline, 1/10 of the faces"]
    black = [r.bits for r in fig10.rows(paper.Reading(black_luminance=0.3), which)]
    counted = [r.bits for r in fig10.rows(paper.Reading(unseen_faces="count"), which)]
    assert black == PINNED_ABLATION["black 0.3"]
    assert counted == PINNED_ABLATION["unseen counted"]


PINNED_ABLATION = {"black 0.3": [10, 13, 10], "unseen counted": [12, 12, 11]}


def test_the_weak_light_acts_through_the_csf(fig10_rows):
    """Decision 6 (docs/model.md): with the black scaled with the light (the default) the weak light's
    contrasts are the full light's and only the CSF's l = 75 cd/m² lowers the level, one bit as the
    paper's; with MODEL_NOTES' fixed display black the dimmer faces over the same black lose contrast
    too, and the level falls a second bit. (At energy 1 the two readings are the same scene.)"""
    by = {r.label: r for r in fig10_rows}
    weak = "feline, low light (energy 0.25)"
    assert (by["feline"].bits, by[weak].bits) == (12, 11)
    assert by[weak].scores[11] < by["feline"].scores[11] < by[weak].scores[11] / 0.85  # S falls by a tenth
    fixed = fig10.rows(paper.Reading(black_scaling="fixed"), [weak])[0]
    assert fixed.bits == 10
    assert fixed.scores[10] < 0.6 * by[weak].scores[10]  # 0.885 against 1.70: the contrasts' share


def test_rabbit_is_seen_from_outside(shared_meshes):
    """bunny_35947 is wound inwards as shared (LICENSES.md); the suite turns it outwards (paper.mesh), as
    the paper's renderings show it. As shared, the scene's light and camera see the inside of its far
    half, and the level was 11 bits (the paper's number, by accident of the winding); from outside it is
    10 (docs/model.md, "Agreement with the paper")."""
    shared = jndmesh.Mesh.load(paper.mesh_dir() / "bunny_35947.ply")
    outward = paper.mesh("bunny_35947")
    assert jndmesh.points_inward(shared) and not jndmesh.points_inward(outward)
    with pytest.warns(jndmesh.InwardFacesWarning):
        inside = jndmesh.select_quantization(shared)
    outside = jndmesh.select_quantization(outward)
    assert (inside.bits, outside.bits) == (11, 10)


def test_fig9_dino_on_the_figure_s_scale(shared_meshes):
    """Fig. 9's dino row. Two vertices of dinosaur_14070 (a fold and a needle) have two-ring normals that
    spread past a right angle from their own, so that the band around the normal was the one light along
    it, under which they saw no change up to the 0.1 D cap; the noise moved them by 0.1 D and lifted the
    MRMS to 1.22e-3 of D, above the figure's axis. Their band is now built around the axis of the smallest
    cone holding those normals (band_axis): none saturates, and the MRMS is on the scale of Fig. 9
    (docs/validation.md)."""
    from validation import fig9_noise

    (_, _, r), = fig9_noise.rows(["dino"]).values()
    assert r["saturated"] == 0
    assert r["mrms"] == pytest.approx(5.88e-4, rel=0.02)
    assert r["mrms"] < paper.FIG9_MRMS_TOP


def test_subdivision_leaves_unseen_faces_alone():
    """Fig. 13's refinement is view-dependent: with unseen faces ignored (the default) no face the camera
    sees from behind is refined, so the back of a sphere lit from the side keeps its visible faces
    (those with c · csf > 1); counting the unseen faces refines them too."""
    V, F = icosphere(2)
    mesh = jndmesh.Mesh(V * 10.0, F)
    scene = jndmesh.Scene(light=jndmesh.DirectionalLight(direction=(1.0, 0.0, 0.0)))
    seen = jndmesh._core.camera_facing_faces(mesh, scene.to_dict())
    visible = np.asarray(jndmesh.analyze(mesh, scene).normalized_contrast) > 1.0
    back = {tuple(sorted(f)) for f in np.asarray(mesh.faces)[~seen & visible]}
    assert len(back) > 50
    share = {}
    for unseen in ("ignore", "count"):
        r = jndmesh.adaptive_subdivide(mesh, scene, max_rounds=1, min_pixels=0.0, unseen_faces=unseen)
        assert r.rounds == 1
        share[unseen] = len(back & {tuple(sorted(f)) for f in np.asarray(r.mesh.faces)}) / len(back)
    # (A red-green closure may still split a back face beside a refined front one.)
    assert share["ignore"] > 0.7 and share["count"] == 0.0, share
    with pytest.raises(jndmesh.InputError, match="unseen_faces"):
        jndmesh.adaptive_subdivide(mesh, unseen_faces="never")


# --------------------------------------------------------------------------------------------------
# the ablation's readings that no library setting carries (validation/fig10_quantization.custom_level)
# --------------------------------------------------------------------------------------------------
def test_custom_level_is_select_quantization_under_the_defaults(shared_meshes):
    """The ablation's own level search, given the defaults, finds select_quantization's level and S."""
    mesh = paper.mesh("lion_vase_2502")
    bits, scores = fig10.custom_level(mesh, paper.DEFAULT)
    q = fig10.level("lion_vase_2502")
    assert bits == q.bits == 8
    for b in (7, 8):
        assert scores[b] == pytest.approx(q.scores[b], rel=1e-12)


def test_axis_grid_quantizes_each_axis_on_its_own_range(real_mesh):
    mesh = real_mesh("lion_vase_2502.ply")  # box 0.605 x 1 x 0.739
    V = np.asarray(mesh.vertices, dtype=np.float64)
    grid = fig10.AxisGrid(mesh)
    for b in (4, 9):
        step = np.ptp(V, axis=0) / (2**b - 1)
        Q = grid.quantize(V, b)
        k = (Q - V.min(axis=0)) / step
        np.testing.assert_allclose(k, np.round(k), atol=1e-6)  # on the grid
        assert np.all(np.abs(Q - V) <= step / 2 * (1 + 1e-9))  # the nearest point
        assert np.all(k.min(axis=0) == 0) and np.allclose(k.max(axis=0), 2**b - 1)  # each axis spans its range
    cube = jndmesh.quantization_grid(mesh)
    assert np.abs(grid.quantize(V, 9) - V).max(axis=0)[0] < np.abs(cube.quantize(V, 9) - V).max(axis=0)[0]


def test_csf_at_the_mean_luminance_keeps_the_contrasts(real_mesh):
    """Peak and black scaled together: every contrast is unchanged, only Eq. 9's l (and so the
    thresholds) moves, to the mean displayed luminance of the seen faces, between black and peak."""
    mesh = real_mesh("bimba_2502.ply")
    scene = jndmesh.Scene()
    moved = fig10.at_mean_luminance(mesh, scene)
    a, b = jndmesh.analyze(mesh, scene), jndmesh.analyze(mesh, moved)
    np.testing.assert_allclose(b.contrast, a.contrast, rtol=1e-12, atol=1e-15)
    assert scene.display.black_luminance < b.global_luminance < 0.9 * a.global_luminance
    assert moved.display.black_luminance / b.global_luminance == pytest.approx(
        scene.display.black_luminance / a.global_luminance, rel=1e-12)
    assert not np.allclose(b.contrast_threshold, a.contrast_threshold)
