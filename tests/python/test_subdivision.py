"""Perceptually adaptive subdivision (paper §5.3, Eq. 20, MODEL_NOTES §9)."""

from __future__ import annotations

import numpy as np
import pytest

import jndmesh
from test_roughness import grid_mesh


@pytest.fixture(scope="module")
def bimba(real_mesh):
    return real_mesh("bimba_2502.ply")


def far_scene(mesh, factor):
    """The default scene with the camera `factor` times farther from the mesh's centre."""
    cam = jndmesh.Scene().camera.fit(mesh)
    c = np.asarray(mesh.bounds).mean(axis=0)
    return jndmesh.Scene(camera=jndmesh.Camera(position=tuple(c + factor * (np.asarray(cam.position) - c)), fov_deg=cam.fov_deg))


def independent_normalized_contrast(mesh, normals, scene, reference, faces):
    """c · csf(f, l) of the given faces from the exact extremes (jndmesh._core.extremes), with the
    frequency and black level written out from MODEL_NOTES §1-4, not through the subdivision code."""
    view = jndmesh.view_geometry(reference, scene)
    cam = np.asarray(view["camera_position"])
    light = np.asarray(scene.light.direction)
    E = min(1.0, scene.light.energy)  # a directional light's effective energy (MODEL_NOTES §4)
    l = scene.display.peak_luminance * E
    # The black shown is black_luminance x E with the light (decision 6), black_luminance when fixed.
    shown = scene.display.black_luminance * (E if scene.display.black_scaling == "with_light" else 1.0)
    b = shown / l
    V, F = np.asarray(mesh.vertices), np.asarray(mesh.faces)
    out = []
    for f in faces:
        P = V[F[f]].T
        e = jndmesh._core.extremes(normals[F[f]].T, light, "exact")
        c = (e["y_max"] - e["y_min"]) / (e["y_max"] + e["y_min"] + 2 * b)
        if c <= 0:
            out.append(0.0)
            continue
        x_max, x_min = P @ np.asarray(e["b_max"]), P @ np.asarray(e["b_min"])
        depth = np.linalg.norm(cam - 0.5 * (x_max + x_min))
        n_px = np.linalg.norm(x_max - x_min) / (2 * depth * view["tan_half_fov"] / view["viewport_height_px"])
        freq = view["d_1deg"] / (n_px / view["ppcm"]) if n_px > 0 else np.inf
        freq = min(max(freq, view["f_min"]), view["f_nyquist"])
        out.append(c * float(jndmesh.csf(freq, l)))
    return np.array(out)


def test_refined_mesh_is_manifold_watertight_and_invisible(bimba):
    trimesh = pytest.importorskip("trimesh")
    scene = jndmesh.Scene(viewer=jndmesh.Viewer(distance_cm=400))
    # Every face, seen by the camera or not (the default leaves the unseen ones as they are).
    s = jndmesh.adaptive_subdivide(bimba, scene, unseen_faces="count")
    assert not s.budget_reached and s.selected_faces == 0 and s.visible_faces == 0
    assert s.faces_per_round[0] == bimba.n_faces and s.faces_per_round[-1] == s.mesh.n_faces > 4 * bimba.n_faces
    st = s.mesh.statistics()  # the Mesh constructor already rejected non-manifold edges and vertices
    assert st["boundary_edges"] == 0 and st["euler_characteristic"] == bimba.statistics()["euler_characteristic"]
    assert trimesh.Trimesh(s.mesh.vertices, s.mesh.faces, process=False).is_watertight
    # Input vertices keep their index and position; carried normals are unit.
    np.testing.assert_array_equal(np.asarray(s.mesh.vertices)[: bimba.n_vertices], bimba.vertices)
    np.testing.assert_allclose(np.linalg.norm(s.normals, axis=1), 1.0, rtol=1e-12)
    # Every face invisible under Eq. 20, checked by the library and, on a sample, independently.
    nc = jndmesh.normalized_contrast(s.mesh, scene, reference=bimba, normals=s.normals)
    assert nc.max() <= 1.0
    sample = np.random.default_rng(0).choice(s.mesh.n_faces, 300, replace=False)
    sample = np.concatenate([sample, np.argsort(nc)[-20:]])  # and the most visible ones
    np.testing.assert_allclose(independent_normalized_contrast(s.mesh, s.normals, scene, bimba, sample), nc[sample],
                               rtol=1e-9, atol=1e-12)
    # Eq. 20 alone (no pixel stop) converges here too, to the same kind of result.
    pure = jndmesh.adaptive_subdivide(bimba, scene, min_pixels=0, unseen_faces="count")
    assert not pure.budget_reached and pure.visible_faces == 0 and pure.mesh.n_faces >= s.mesh.n_faces
    assert jndmesh.normalized_contrast(pure.mesh, scene, reference=bimba, normals=pure.normals).max() <= 1.0
    # The input had visible faces, and the independent check agrees on it too.
    nc0 = jndmesh.normalized_contrast(bimba, scene)
    assert (nc0 > 1).sum() > 100
    # The default: the faces the camera sees are invisible; fewer faces than refining every one.
    seen_only = jndmesh.adaptive_subdivide(bimba, scene)
    assert seen_only.selected_faces == 0 and seen_only.visible_faces == 0 and seen_only.mesh.n_faces < s.mesh.n_faces
    nc1 = jndmesh.normalized_contrast(seen_only.mesh, scene, reference=bimba, normals=seen_only.normals)
    assert nc1[jndmesh._core.camera_facing_faces(seen_only.mesh, scene.to_dict())].max() <= 1.0
    picks = np.argsort(nc0)[-10:]
    np.testing.assert_allclose(independent_normalized_contrast(bimba, np.asarray(bimba.vertex_normals), scene, bimba, picks),
                               nc0[picks], rtol=1e-9)


@pytest.mark.parametrize("scaling", ["with_light", "fixed"])
def test_criterion_under_a_weak_light(bimba, scaling):
    """Eq. 20 at energy 0.25: the library's c · csf against the independent one and against analyze()'s,
    under both black scalings (the subdivision's black is the analysis's)."""
    scene = jndmesh.Scene(light=jndmesh.DirectionalLight(energy=0.25), display=jndmesh.Display(black_scaling=scaling))
    nc = jndmesh.normalized_contrast(bimba, scene)
    np.testing.assert_allclose(nc, jndmesh.analyze(bimba, scene).normalized_contrast, rtol=1e-12, atol=1e-15)
    picks = np.concatenate([np.argsort(nc)[-10:], np.random.default_rng(1).choice(bimba.n_faces, 40, replace=False)])
    np.testing.assert_allclose(independent_normalized_contrast(bimba, np.asarray(bimba.vertex_normals), scene, bimba,
                                                               picks), nc[picks], rtol=1e-9, atol=1e-12)


def test_farther_views_need_fewer_faces(bimba):
    near = jndmesh.adaptive_subdivide(bimba, jndmesh.Scene(viewer=jndmesh.Viewer(distance_cm=200)))
    far = jndmesh.adaptive_subdivide(bimba, jndmesh.Scene(viewer=jndmesh.Viewer(distance_cm=400)))
    assert far.mesh.n_faces < near.mesh.n_faces
    # (With unseen faces ignored, faces at the silhouette that turn towards the camera as it is refined
    # trickle in for a few more rounds: 11 at 4x.)
    cam4 = jndmesh.adaptive_subdivide(bimba, far_scene(bimba, 4), max_rounds=20)
    cam8 = jndmesh.adaptive_subdivide(bimba, far_scene(bimba, 8), max_rounds=20)
    assert cam8.mesh.n_faces < cam4.mesh.n_faces
    assert cam8.selected_faces == 0 and cam4.selected_faces == 0


def test_budget_is_respected_and_most_visible_faces_go_first(bimba):
    s = jndmesh.adaptive_subdivide(bimba, max_faces=20000)
    assert s.budget_reached and s.mesh.n_faces <= 20000
    assert s.mesh.n_faces > 15000  # the budget is used, not abandoned at the first overflow
    t = jndmesh.adaptive_subdivide(bimba, max_faces=20000)
    np.testing.assert_array_equal(s.mesh.faces, t.mesh.faces)  # deterministic
    with pytest.raises(jndmesh.InputError, match="max_faces"):
        jndmesh.adaptive_subdivide(bimba, max_faces=0)


def test_flat_region_is_never_refined():
    # A plane with a bump in one corner: faces of the flat part away from the bump stay as they were.
    V, F = grid_mesh(16, z=lambda x, y: 0.15 * np.exp(-((x - 0.2) ** 2 + (y - 0.2) ** 2) / 0.01))
    V[:, 2] = np.where(np.abs(V[:, 2]) < 1e-12, 0.0, V[:, 2])
    mesh = jndmesh.Mesh(V, F)
    s = jndmesh.adaptive_subdivide(mesh, jndmesh.Scene(light=jndmesh.DirectionalLight((0.3, 0.2, 1.0))), max_faces=60000)
    assert s.mesh.n_faces > mesh.n_faces
    out = {tuple(sorted(f)) for f in np.asarray(s.mesh.faces).tolist()}
    # Faces whose vertices all lie more than 0.35 from the bump's centre see only flat normals.
    far = np.linalg.norm(V[:, :2] - 0.2, axis=1) > 0.35
    far_faces = [tuple(sorted(f)) for f in F.tolist() if far[f].all()]
    assert len(far_faces) > 200
    assert all(f in out for f in far_faces)
    new = np.asarray(s.mesh.vertices)[mesh.n_vertices:]
    assert np.all(np.linalg.norm(new[:, :2] - 0.2, axis=1) < 0.45)


def test_contour_criterion_refines_the_contour(bimba):
    V, F = np.asarray(bimba.vertices), np.asarray(bimba.faces)
    cam = np.asarray(jndmesh.view_geometry(bimba)["camera_position"])
    n = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    front = np.einsum("ij,ij->i", n, cam - V[F].mean(axis=1)) > 0
    edges = {}
    contour = np.zeros(len(F), bool)
    for f, tri in enumerate(F.tolist()):
        for k in range(3):
            key = tuple(sorted((tri[k], tri[(k + 1) % 3])))
            if key in edges and front[edges[key]] != front[f]:
                contour[f] = contour[edges[key]] = True
            edges.setdefault(key, f)
    s = jndmesh.adaptive_subdivide(bimba, criterion="contour", max_rounds=1)
    out = {tuple(sorted(f)) for f in np.asarray(s.mesh.faces).tolist()}
    split = np.array([tuple(sorted(t)) not in out for t in F.tolist()])
    assert np.all(split[contour])  # every contour face (all span more than a pixel here) is refined
    assert split.sum() < 3 * contour.sum()  # and little else (the conforming closure)
    vis = jndmesh.adaptive_subdivide(bimba, max_rounds=1)
    out_v = {tuple(sorted(f)) for f in np.asarray(vis.mesh.faces).tolist()}
    split_v = np.array([tuple(sorted(t)) not in out_v for t in F.tolist()])
    # The perceptual criterion refines the rough interior, away from the contour, too.
    assert split_v[~contour].sum() > 2 * split[~contour].sum()


def test_progress_cancellation_threads_and_bad_input(bimba, restore_threads):
    rounds = []
    jndmesh.adaptive_subdivide(bimba, max_rounds=2, progress=lambda r, n: rounds.append((r, n)))
    assert [r for r, _ in rounds] == [1, 2]
    with pytest.raises(jndmesh.Cancelled):
        jndmesh.adaptive_subdivide(bimba, max_rounds=2, progress=lambda r, n: False)
    jndmesh.set_num_threads(1)
    a = jndmesh.adaptive_subdivide(bimba, max_faces=15000)
    jndmesh.set_num_threads(2)
    b = jndmesh.adaptive_subdivide(bimba, max_faces=15000)
    np.testing.assert_array_equal(a.mesh.vertices, b.mesh.vertices)
    np.testing.assert_array_equal(a.mesh.faces, b.mesh.faces)
    with pytest.raises(jndmesh.InputError, match="flat"):
        jndmesh.adaptive_subdivide(bimba, jndmesh.Scene(shading="flat"))
    with pytest.raises(jndmesh.InputError, match="alpha"):
        jndmesh.adaptive_subdivide(bimba, alpha=1.5)
    with pytest.raises(jndmesh.InputError, match="criterion"):
        jndmesh.adaptive_subdivide(bimba, criterion="curvature")
    with pytest.raises(jndmesh.InputError, match="min_pixels"):
        jndmesh.adaptive_subdivide(bimba, min_pixels=-1)
