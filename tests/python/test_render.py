"""The rasterizer (render.hpp) against the model: every pixel's shading within its face's analytic
[Ymin, Ymax] (MODEL_NOTES §2), visibility of the right faces, determinism, and the PNG output."""

from __future__ import annotations

import numpy as np
import pytest

import jndmesh

pytest.importorskip("PIL")


def relative_extremes(mesh, scene):
    a = jndmesh.analyze(mesh, scene)
    return ((np.asarray(a.luminance_min) - a.black_luminance) / a.global_luminance,
            (np.asarray(a.luminance_max) - a.black_luminance) / a.global_luminance)


@pytest.mark.parametrize("light", [(0.0, 0.0, 1.0), (0.6, 0.3, 0.75)])
def test_pixels_stay_within_each_faces_analytic_luminance_bounds(sample_mesh, light):
    scene = jndmesh.Scene(light=jndmesh.DirectionalLight(light))
    r = jndmesh.rasterize(sample_mesh, scene)
    assert r["shading"].shape == (1200, 1600)
    face, Y = r["face"], r["shading"]
    seen = face >= 0
    assert 0.02 < seen.mean() < 0.9  # neither blank nor filled
    assert np.all(np.isnan(Y[~seen])) and np.all(np.isfinite(Y[seen]))
    lo, hi = relative_extremes(sample_mesh, scene)
    f = face[seen]
    tol = 2e-6  # float32 storage of the shading
    assert np.all(Y[seen] >= lo[f] - tol) and np.all(Y[seen] <= hi[f] + tol)
    bc = r["barycentric"][seen]
    assert bc.min() >= -1e-6 and np.allclose(bc.sum(axis=1), 1.0, atol=1e-5)
    # The extremes are reached: somewhere on the image each bound is approached (the brightest pixels
    # near 1 under a light the mesh faces somewhere).
    assert Y[seen].max() > 0.98 and np.unique(f).size > 0.3 * sample_mesh.n_faces


def test_nearest_faces_win(sample_mesh):
    # The sample mesh is closed: what the camera sees faces it (silhouette pixels aside).
    r = jndmesh.rasterize(sample_mesh)
    seen = r["face"] >= 0
    V, F = np.asarray(sample_mesh.vertices), np.asarray(sample_mesh.faces)
    eye = np.asarray(jndmesh.view_geometry(sample_mesh)["camera_position"])
    f = r["face"][seen]
    n = np.cross(V[F[f, 1]] - V[F[f, 0]], V[F[f, 2]] - V[F[f, 0]])
    facing = np.einsum("ij,ij->i", n, eye - V[F[f]].mean(axis=1)) > 0
    assert facing.mean() > 0.995
    # Two squares, the nearer one in front: its face index wherever both project.
    quad = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], float)
    V2 = np.vstack([quad, quad * 0.5 + [0, 0, 0.5]])
    F2 = np.array([[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]])
    scene = jndmesh.Scene(camera=jndmesh.Camera(position=(0, 0, 5)))
    r2 = jndmesh.rasterize(jndmesh.Mesh(V2, F2), scene, width=200, height=200)
    centre = r2["face"][95:105, 95:105]
    assert np.all(centre >= 2)


def test_deterministic_across_threads_and_point_light(sample_mesh, restore_threads):
    jndmesh.set_num_threads(1)
    a = jndmesh.rasterize(sample_mesh, width=640, height=480)
    jndmesh.set_num_threads(2)
    b = jndmesh.rasterize(sample_mesh, width=640, height=480)
    np.testing.assert_array_equal(a["face"], b["face"])
    np.testing.assert_array_equal(a["shading"], b["shading"])
    scene = jndmesh.Scene(light=jndmesh.PointLight(position=(0.0, 1.0, 3.0)))
    p = jndmesh.rasterize(sample_mesh, scene, width=640, height=480)
    assert np.nanmax(p["shading"]) > 0.5 and not np.array_equal(p["shading"], a["shading"], equal_nan=True)


def test_png_pictures_with_values_and_colour_bar(sample_mesh, tmp_path):
    from PIL import Image

    img = jndmesh.render(sample_mesh, path=tmp_path / "shade.png", width=400, height=300)
    back = np.asarray(Image.open(tmp_path / "shade.png"))
    assert back.shape == (300, 400, 3) and 0 < back.mean() < 255 and back.min() < 100
    np.testing.assert_array_equal(back, np.asarray(img))
    t = np.asarray(jndmesh.jnd(sample_mesh).threshold)
    per_vertex = jndmesh.render(sample_mesh, values=t, path=tmp_path / "jnd.png", width=400, height=300)
    assert per_vertex.size[0] > 400  # the colour bar widens it
    per_face = jndmesh.render(sample_mesh, values=np.arange(sample_mesh.n_faces), width=400, height=300)
    assert len(np.unique(np.asarray(per_face).reshape(-1, 3), axis=0)) > 50
    with pytest.raises(jndmesh.InputError, match="one entry per vertex"):
        jndmesh.render(sample_mesh, values=np.ones(7))
    with pytest.raises(jndmesh.InputError, match="image size"):
        jndmesh.rasterize(sample_mesh, width=100000, height=10)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["jnd.png", "shade.png"]


def test_pictures_are_framed_from_the_scenes_camera_on_a_neutral_background(sample_mesh):
    """The picture keeps the scene's camera position and direction but narrows the field so the mesh
    fills it (90 % of its larger relative extent; the unframed view is the model's own), on mid grey."""
    raw = jndmesh.rasterize(sample_mesh, width=400, height=300)
    framed = jndmesh.rasterize(sample_mesh, width=400, height=300, frame=True)
    covered = lambda r: float(np.mean(r["face"] >= 0))  # noqa: E731
    assert covered(framed) > 1.3 * covered(raw)
    rows, cols = np.nonzero(framed["face"] >= 0)
    # The mesh spans the frame's height or width, with the margin (5 % a side), and stays centred.
    assert max((rows.max() - rows.min()) / 300, (cols.max() - cols.min()) / 400) > 0.85
    assert rows.min() > 0 and cols.min() > 0 and rows.max() < 299 and cols.max() < 399
    # The same faces are seen first from the same camera: framing only zooms.
    seen_raw = set(np.unique(raw["face"][raw["face"] >= 0]))
    seen_framed = set(np.unique(framed["face"][framed["face"] >= 0]))
    assert len(seen_raw & seen_framed) > 0.9 * len(seen_raw)
    img = np.asarray(jndmesh.render(sample_mesh, width=400, height=300))
    background = framed["face"] < 0
    from jndmesh.render import BACKGROUND

    assert np.all(img[background] == BACKGROUND)
    assert np.mean(img[~background]) > np.mean(BACKGROUND)  # the lit mesh is brighter than the grey


@pytest.mark.parametrize("scaling", ["with_light", "fixed"])
def test_pictures_show_the_analysis_s_luminance(sample_mesh, scaling):
    """Grey = ((black + l Y) / peak)^(1/2.2) with the analysis's effective energy: a light of energy 2
    is capped at 1 (the same picture as energy 1), and a far point light dims the picture by (D / d)²,
    its black included under black_scaling='with_light' (decision 6)."""
    display = jndmesh.Display(black_scaling=scaling)
    pic = lambda light: np.asarray(jndmesh.render(sample_mesh, jndmesh.Scene(light=light, display=display),  # noqa: E731
                                                  width=200, height=150), dtype=np.float64)
    with pytest.warns(RuntimeWarning, match="capped"):
        jndmesh.analyze(sample_mesh, jndmesh.Scene(light=jndmesh.DirectionalLight(energy=2.0)))
    np.testing.assert_array_equal(pic(jndmesh.DirectionalLight(energy=2.0)), pic(jndmesh.DirectionalLight()))
    # A point light three diagonals away on the camera's axis (E = 1/9): every pixel's grey is its shading
    # under the analysis's l and displayed black, and the picture is far darker than under E = 1.
    lo, hi = sample_mesh.bounds
    far = jndmesh.PointLight(position=tuple(0.5 * (lo + hi) + np.array([0.0, 0.0, 3.0 * sample_mesh.diagonal])))
    r = jndmesh.rasterize(sample_mesh, jndmesh.Scene(light=far, display=display), width=200, height=150, frame=True)
    seen = r["face"] >= 0
    a = jndmesh.analyze(sample_mesh, jndmesh.Scene(light=far, display=display))
    assert a.effective_energy == pytest.approx(1 / 9, rel=1e-12)
    grey = pic(far)[..., 0][seen]
    expected = 255 * ((a.black_luminance + a.global_luminance * r["shading"][seen]) / 300.0) ** (1 / 2.2)
    assert np.abs(grey - expected).max() <= 1.0  # 8-bit rounding
    assert grey.mean() < 0.6 * pic(jndmesh.DirectionalLight())[..., 0][seen].mean()


def test_value_maps_have_a_titled_colour_bar_with_ticks(sample_mesh):
    img = np.asarray(jndmesh.render(sample_mesh, values=np.arange(sample_mesh.n_vertices, dtype=float),
                                    width=400, height=300, label="JND / D"))
    labels = img[:, 428:]  # right of the ramp and its ticks: the title and the tick labels
    dark = np.all(labels < 40, axis=2)  # black text on the grey
    rows = np.flatnonzero(dark.any(axis=1))
    # The title above the ramp, and five tick labels down it: dark rows in at least six separate bands.
    bands = 1 + int(np.sum(np.diff(rows) > 3))
    assert bands >= 6, bands
