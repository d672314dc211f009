"""The [WTM12] local roughness (MODEL_NOTES §9) against an independent loop implementation, libigl's
angle deficit and cotangent matrix, and analytic cases (a plane, a regular icosahedron)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import jndmesh


def reference_roughness(V, F, lo=0.001, hi=1000.0):
    """Straight from MODEL_NOTES §9, one face and corner at a time."""
    n = len(V)
    angle_sum = np.zeros(n)
    edge_faces = {}
    half = {}  # (i, j), i < j -> list of clamped half cotangents of the angles opposite the edge
    for f in F:
        for k in range(3):
            p, a, b = f[k], f[(k + 1) % 3], f[(k + 2) % 3]
            e1, e2 = V[a] - V[p], V[b] - V[p]
            s, c = np.linalg.norm(np.cross(e1, e2)), float(np.dot(e1, e2))
            angle_sum[p] += math.atan2(s, c)
            cot = c / s if s > 0 else math.copysign(math.inf, c if c != 0 else 1.0)
            key = (min(a, b), max(a, b))
            half.setdefault(key, []).append(min(max(0.5 * cot, lo), hi))
            edge_faces[key] = edge_faces.get(key, 0) + 1
    boundary = np.zeros(n, bool)
    for (a, b), count in edge_faces.items():
        if count == 1:
            boundary[a] = boundary[b] = True
    used = np.zeros(n, bool)
    used[np.unique(F)] = True
    K = np.where(boundary, math.pi, 2 * math.pi) - angle_sum
    K[~used] = 0.0
    absK = np.abs(K)
    num, den = np.zeros(n), np.zeros(n)
    for (a, b), hs in half.items():
        w = sum(hs)
        num[a] += w * absK[b]
        den[a] += w
        num[b] += w * absK[a]
        den[b] += w
    lr = np.where(den > 0, np.abs(absK - num / np.where(den > 0, den, 1.0)), 0.0)
    return K, lr


def grid_mesh(n=8, z=lambda x, y: 0.0 * x):
    xs = np.linspace(0.0, 1.0, n + 1)
    X, Y = np.meshgrid(xs, xs, indexing="ij")
    V = np.column_stack([X.ravel(), Y.ravel(), z(X, Y).ravel()])
    F = []
    for i in range(n):
        for j in range(n):
            a, b, c, d = i * (n + 1) + j, (i + 1) * (n + 1) + j, (i + 1) * (n + 1) + j + 1, i * (n + 1) + j + 1
            F += [(a, b, c), (a, c, d)]
    return V, np.array(F)


@pytest.mark.parametrize("name", ["bimba_2502.ply", "lion_vase_2502.ply", "sample"])
def test_matches_independent_implementation_on_real_meshes(real_mesh, name):
    mesh = real_mesh(name)
    V, F = np.asarray(mesh.vertices), np.asarray(mesh.faces)
    K, lr = reference_roughness(V, F)
    np.testing.assert_allclose(jndmesh.angle_deficit(mesh), K, rtol=0, atol=1e-11)
    np.testing.assert_allclose(jndmesh.roughness(mesh), lr, rtol=1e-10, atol=1e-12)


def test_open_mesh_with_clamped_weights_matches_independent_implementation():
    # A bumpy open grid with a skewed row: obtuse angles (clamped at 0.001) and a boundary (pi - sum).
    V, F = grid_mesh(10, z=lambda x, y: 0.05 * np.sin(7 * x) * np.cos(5 * y))
    V[::11, 0] += 0.04  # shear one column to make obtuse corners
    mesh = jndmesh.Mesh(V, F)
    K, lr = reference_roughness(V, F)
    np.testing.assert_allclose(jndmesh.angle_deficit(mesh), K, atol=1e-12)
    np.testing.assert_allclose(jndmesh.roughness(mesh), lr, rtol=1e-10, atol=1e-12)


def test_angle_deficit_matches_libigl_on_a_closed_mesh(real_mesh):
    igl = pytest.importorskip("igl")
    mesh = real_mesh("bimba_2502.ply")
    V, F = np.asarray(mesh.vertices, dtype=np.float64), np.asarray(mesh.faces, dtype=np.int64)
    assert mesh.statistics()["boundary_edges"] == 0
    np.testing.assert_allclose(jndmesh.angle_deficit(mesh), igl.gaussian_curvature(V, F), atol=1e-10)


def test_roughness_matches_libigl_cotangent_weights_where_no_clamp_applies():
    igl = pytest.importorskip("igl")
    V, F = igl.icosahedron()
    V, F = igl.loop(V, F, 2)  # smooth, all angles acute: every cot / 2 lies inside [0.001, 1000]
    V = V * np.array([1.0, 0.8, 1.3])  # an ellipsoid-like shape: non-uniform curvature
    mesh = jndmesh.Mesh(V, F)
    L = igl.cotmatrix(V, F).tocsr()
    W = L - __import__("scipy").sparse.diags(L.diagonal())  # off-diagonal (cot a + cot b) / 2
    assert W.data.min() > 0.002 and W.data.max() < 2000
    absK = np.abs(igl.gaussian_curvature(V, F))
    expected = np.abs(absK - (W @ absK) / np.asarray(W.sum(axis=1)).ravel())
    np.testing.assert_allclose(jndmesh.roughness(mesh), expected, rtol=1e-9, atol=1e-13)


def test_plane_has_zero_roughness_away_from_its_corners():
    V, F = grid_mesh(8)
    mesh = jndmesh.Mesh(V, F)
    K = jndmesh.angle_deficit(mesh)
    corners = np.flatnonzero((np.isclose(V[:, 0], 0) | np.isclose(V[:, 0], 1)) & (np.isclose(V[:, 1], 0) | np.isclose(V[:, 1], 1)))
    # Interior and straight-boundary vertices are flat (K = 0); a square corner has pi - pi/2 (or the
    # corner split into two 45-degree angles: same sum).
    np.testing.assert_allclose(np.delete(K, corners), 0.0, atol=1e-12)
    np.testing.assert_allclose(K[corners], math.pi / 2, atol=1e-12)
    lr = jndmesh.roughness(mesh)
    far = np.min(np.linalg.norm(V[:, None, :2] - V[corners][None, :, :2], axis=2), axis=1) > 0.2
    assert far.sum() > 40
    np.testing.assert_allclose(lr[far], 0.0, atol=1e-12)
    assert lr[corners].min() > 0.1


def test_regular_icosahedron_is_uniformly_curved_hence_not_rough():
    igl = pytest.importorskip("igl")
    V, F = igl.icosahedron()
    mesh = jndmesh.Mesh(V, F)
    # Five equilateral corners of pi/3 at each vertex: deficit 2 pi - 5 pi / 3 = pi / 3.
    np.testing.assert_allclose(jndmesh.angle_deficit(mesh), math.pi / 3, atol=1e-12)
    np.testing.assert_allclose(jndmesh.roughness(mesh), 0.0, atol=1e-12)


def test_deterministic_across_threads_and_no_nan_on_degenerate_input(real_mesh, restore_threads):
    mesh = real_mesh("bimba_2502.ply")
    jndmesh.set_num_threads(1)
    a = np.array(jndmesh.roughness(mesh))
    jndmesh.set_num_threads(2)
    assert np.array_equal(a, jndmesh.roughness(mesh))
    # A zero-area (collinear) face beside a proper one, and an unreferenced vertex: finite values,
    # 0 for the unreferenced vertex.
    V = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [1, 1, 0], [5, 5, 5]], dtype=float)
    mesh = jndmesh.Mesh(V, np.array([[0, 1, 3], [1, 2, 3], [0, 2, 1]])[:2])
    lr = jndmesh.roughness(mesh)
    assert np.all(np.isfinite(lr)) and lr[4] == 0.0
    flat = jndmesh.Mesh(np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [1, 1, 0]], float), np.array([[0, 1, 2], [0, 2, 3]]))
    assert np.all(np.isfinite(jndmesh.roughness(flat))) and np.all(np.isfinite(jndmesh.angle_deficit(flat)))


def test_bad_parameters_raise(sample_mesh):
    with pytest.raises(jndmesh.InputError, match="half-weight"):
        jndmesh.roughness(sample_mesh, min_half_weight=0.0)
    with pytest.raises(jndmesh.InputError, match="half-weight"):
        jndmesh.roughness(sample_mesh, min_half_weight=2.0, max_half_weight=1.0)
    with pytest.raises(TypeError):
        jndmesh.roughness(np.zeros((3, 3)))
