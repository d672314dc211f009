"""MRMS and Hausdorff distances (MODEL_NOTES §9) on analytic cases and against trimesh's closest points."""

from __future__ import annotations

import numpy as np
import pytest

import jndmesh

from test_roughness import grid_mesh


def test_offset_plane_is_at_its_offset_both_ways():
    V, F = grid_mesh(6)
    W = V + np.array([0.0, 0.0, 0.0125])
    d = jndmesh.surface_distance((V, F), (W, F), samples=20_000)
    for value in (d.rms_ab, d.rms_ba, d.max_ab, d.max_ba, d.mrms, d.hausdorff):
        assert value == pytest.approx(0.0125, rel=1e-9)
    assert jndmesh.mrms((V, F), (V, F), samples=5000) < 1e-15


def test_scaled_sphere_is_at_the_radius_difference():
    igl = pytest.importorskip("igl")
    V, F = igl.icosahedron()
    V, F = igl.loop(V, F, 4)
    V /= np.linalg.norm(V, axis=1, keepdims=True)
    a, b = jndmesh.Mesh(V, F), jndmesh.Mesh(1.01 * V, F)
    # Points of the inner sphere lie 0.01 r below the outer one (r in [cos(sag), 1]: within 0.1 %).
    assert jndmesh.mrms(a, b, samples=50_000) == pytest.approx(0.01, rel=2e-3)
    assert jndmesh.hausdorff(a, b, samples=50_000) == pytest.approx(0.01, rel=2e-3)  # vertex to vertex


def test_one_sided_rms_matches_trimesh_closest_points(real_mesh):
    trimesh = pytest.importorskip("trimesh")
    mesh = real_mesh("bimba_2502.ply")
    noisy = jndmesh.inject_noise(mesh, "uniform", beta=2e-3, seed=3).vertices
    F = np.asarray(mesh.faces)
    points = jndmesh.sample_surface(np.asarray(mesh.vertices), F, 4000, seed=11)
    _, dist, _ = trimesh.proximity.closest_point(trimesh.Trimesh(noisy, F, process=False), points)
    d = jndmesh.surface_distance(mesh, (noisy, F), samples=4000, seed=11)
    # trimesh's candidate search now and then misses the nearest triangle (16 of these 4000 points,
    # by < 1e-5), never finding a closer one: ours is at most trimesh's and agrees to 1e-4.
    theirs = float(np.sqrt(np.mean(dist**2)))
    assert theirs * (1 - 1e-4) <= d.rms_ab <= theirs * (1 + 1e-12)
    assert d.max_ab >= float(dist.max())
    # Noise of 2e-3 along the normals: every vertex is 2e-3 away, the surfaces about as far.
    assert 0.5e-3 < d.mrms < 2.0e-3


def test_hausdorff_is_at_least_libigls_vertex_based_value(real_mesh):
    igl = pytest.importorskip("igl")
    mesh = real_mesh("lion_vase_2502.ply")
    V, F = np.asarray(mesh.vertices, dtype=np.float64), np.asarray(mesh.faces, dtype=np.int64)
    W = jndmesh.inject_noise(mesh, "uniform", beta=1e-3, seed=1).vertices
    ours = jndmesh.hausdorff(mesh, (W, F), samples=50_000)
    theirs = igl.hausdorff(V, F, W, F)
    assert theirs - 1e-12 <= ours <= 1.001e-3 * 1.0001 + 1e-12  # no point is farther than the noise


def test_sampling_is_area_weighted_and_seeded():
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [3, 0, 0], [3, 3, 0]], dtype=float)
    F = np.array([[0, 1, 2], [1, 3, 4]])  # areas 0.5 and 3
    P = jndmesh.sample_surface(V, F, 70_000, seed=5)
    in_second = P[:, 0] > 1.0 + 1e-12
    assert in_second.mean() == pytest.approx(3.0 / 3.5, abs=0.005)
    assert np.array_equal(P, jndmesh.sample_surface(V, F, 70_000, seed=5))
    assert not np.array_equal(P, jndmesh.sample_surface(V, F, 70_000, seed=6))


def test_bad_input_raises():
    V, F = grid_mesh(2)
    with pytest.raises(jndmesh.InputError):
        jndmesh.mrms((V, F), "not a mesh")
    bad = V.copy()
    bad[0, 0] = np.nan
    with pytest.raises(jndmesh.InputError):
        jndmesh.mrms((V, F), (bad, F))
    with pytest.raises(jndmesh.InputError, match="zero area"):
        jndmesh.sample_surface(np.zeros((3, 3)), np.array([[0, 1, 2]]), 10)
    with pytest.raises(jndmesh.InputError, match="samples"):
        jndmesh.mrms((V, F), (V, F), samples=0)
