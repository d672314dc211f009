"""jndmesh.Mesh from arrays: normals, areas, bounds, statistics, neighbourhoods, input handling,
zero-copy views, threading and pickling, each checked against independent evidence (NumPy brute
force, libigl, trimesh, closed-form cases)."""

from __future__ import annotations

import copy
import gc
import os
import pickle
import subprocess
import sys
import tracemalloc
from types import SimpleNamespace

import igl
import numpy as np
import pytest
import trimesh

import jndmesh
from jndmesh import Mesh

# Small real meshes keep the suite fast; bunny_35947 is the open one (5 holes, unreferenced vertices).
SMALL_REAL = ["bimba_2502.ply", "lion_vase_2502.ply", "bunny_3301.ply", "spot_2930.ply"]
OPEN_REAL = "bunny_35947.ply"


# --------------------------------------------------------------------------------------------------
# independent reference implementations
# --------------------------------------------------------------------------------------------------


def unitize(a: np.ndarray) -> np.ndarray:
    """Rows scaled to unit length; zero rows stay zero."""
    n = np.linalg.norm(a, axis=1, keepdims=True)
    return np.divide(a, n, out=np.zeros_like(a), where=n > 0)


def brute_force_geometry(V: np.ndarray, F: np.ndarray):
    """(vertex normals, face normals, face areas), area-weighted, with np.add.at."""
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F, dtype=np.int64)
    cross = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    summed = np.zeros_like(V)
    for corner in range(3):
        np.add.at(summed, F[:, corner], cross)
    return unitize(summed), unitize(cross), 0.5 * np.linalg.norm(cross, axis=1)


def brute_force_neighbourhoods(n_vertices: int, F: np.ndarray):
    """Python-set versions of vertex_faces, vertex_neighbors and two_ring_faces."""
    vertex_faces = [set() for _ in range(n_vertices)]
    neighbors = [set() for _ in range(n_vertices)]
    for f, (a, b, c) in enumerate(F.tolist()):
        for v in (a, b, c):
            vertex_faces[v].add(f)
        neighbors[a] |= {b, c}
        neighbors[b] |= {a, c}
        neighbors[c] |= {a, b}
    two_ring = [vertex_faces[v].union(*(vertex_faces[w] for w in neighbors[v])) for v in range(n_vertices)]
    return vertex_faces, neighbors, two_ring


def csr_of(rows):
    """(offsets, indices) of a list of sets, each row sorted."""
    offsets = np.zeros(len(rows) + 1, dtype=np.int64)
    offsets[1:] = np.cumsum([len(r) for r in rows])
    indices = np.array([i for r in rows for i in sorted(r)], dtype=np.int64)
    return offsets, indices


def brute_force_face_adjacency(F: np.ndarray) -> np.ndarray:
    """Entry (f, i): the face holding the directed edge (F[f, i+1], F[f, i]), or -1."""
    owner = {}
    for f, tri in enumerate(F.tolist()):
        for i in range(3):
            owner[(tri[i], tri[(i + 1) % 3])] = f
    out = np.full(F.shape, -1, dtype=np.int64)
    for f, tri in enumerate(F.tolist()):
        for i in range(3):
            out[f, i] = owner.get((tri[(i + 1) % 3], tri[i]), -1)
    return out


def plane_grid(nx: int, ny: int, jitter: float = 0.0, seed: int = 0):
    """Counter-clockwise triangulated grid of [0, 2] x [-1, 1.5] in the plane z = 0 (interior
    vertices optionally jittered in x and y by up to `jitter` grid spacings)."""
    x, y = np.meshgrid(np.linspace(0.0, 2.0, nx), np.linspace(-1.0, 1.5, ny), indexing="ij")
    if jitter:
        rng = np.random.default_rng(seed)
        x[1:-1, 1:-1] += rng.uniform(-jitter, jitter, (nx - 2, ny - 2)) * 2.0 / (nx - 1)
        y[1:-1, 1:-1] += rng.uniform(-jitter, jitter, (nx - 2, ny - 2)) * 2.5 / (ny - 1)
    V = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], axis=1)
    idx = np.arange(nx * ny).reshape(nx, ny)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    F = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)]).astype(np.int32)
    return V, F


def small_test_mesh():
    """Icosphere (42 vertices, so int8 indices fit) with float32-representable coordinates."""
    ico = trimesh.creation.icosphere(subdivisions=1)
    V = np.asarray(ico.vertices, dtype=np.float32).astype(np.float64)
    return V, np.asarray(ico.faces, dtype=np.int32)


# --------------------------------------------------------------------------------------------------
# normals and areas
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", SMALL_REAL + [OPEN_REAL])
def test_normals_and_areas_match_numpy_brute_force(real_mesh, name):
    mesh = real_mesh(name)
    vn, fn, areas = brute_force_geometry(mesh.vertices, mesh.faces)
    np.testing.assert_allclose(mesh.vertex_normals, vn, rtol=0, atol=1e-12)
    np.testing.assert_allclose(mesh.face_normals, fn, rtol=0, atol=1e-12)
    np.testing.assert_allclose(mesh.face_areas, areas, rtol=1e-12, atol=0)


@pytest.mark.parametrize("name", SMALL_REAL + [OPEN_REAL])
def test_vertex_normals_match_libigl_area_weighting(real_mesh, name):
    mesh = real_mesh(name)
    ref = igl.per_vertex_normals(mesh.vertices, mesh.faces.astype(np.int64), igl.PER_VERTEX_NORMALS_WEIGHTING_TYPE_AREA)
    # libigl gives NaN for unreferenced vertices; jndmesh gives the zero vector there.
    referenced = np.zeros(mesh.n_vertices, dtype=bool)
    referenced[mesh.faces.ravel()] = True
    assert np.isfinite(ref[referenced]).all()
    np.testing.assert_allclose(mesh.vertex_normals[referenced], ref[referenced], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(mesh.vertex_normals[~referenced], 0.0)


@pytest.mark.parametrize("name", SMALL_REAL + [OPEN_REAL])
def test_normals_and_areas_match_trimesh(real_mesh, name):
    mesh = real_mesh(name)
    tm = trimesh.Trimesh(mesh.vertices, mesh.faces, process=False)
    np.testing.assert_allclose(mesh.face_normals, tm.face_normals, rtol=0, atol=1e-12)
    np.testing.assert_allclose(mesh.face_areas, tm.area_faces, rtol=1e-12, atol=0)
    # trimesh's own vertex_normals are angle-weighted (checked against libigl below), so the
    # area-weighted reference is built from trimesh's face normals scaled by trimesh's face areas.
    area_weighted = trimesh.geometry.mean_vertex_normals(
        mesh.n_vertices, mesh.faces, tm.face_normals * tm.area_faces[:, None])
    np.testing.assert_allclose(mesh.vertex_normals, area_weighted, rtol=0, atol=1e-12)


def test_trimesh_default_vertex_normals_are_angle_weighted_not_area_weighted(sample_mesh):
    """Why the trimesh cross-check above does not use tm.vertex_normals."""
    tm = trimesh.Trimesh(sample_mesh.vertices, sample_mesh.faces, process=False)
    angle = igl.per_vertex_normals(sample_mesh.vertices, sample_mesh.faces.astype(np.int64),
                                   igl.PER_VERTEX_NORMALS_WEIGHTING_TYPE_ANGLE)
    np.testing.assert_allclose(tm.vertex_normals, angle, rtol=0, atol=1e-12)
    assert np.abs(tm.vertex_normals - sample_mesh.vertex_normals).max() > 1e-3


@pytest.mark.parametrize("jitter", [0.0, 0.3])
def test_plane_grid_normals_are_exactly_plus_z(jitter):
    V, F = plane_grid(9, 7, jitter=jitter)
    mesh = Mesh(V, F)
    np.testing.assert_array_equal(mesh.vertex_normals, np.tile([0.0, 0.0, 1.0], (len(V), 1)))
    np.testing.assert_array_equal(mesh.face_normals, np.tile([0.0, 0.0, 1.0], (len(F), 1)))
    np.testing.assert_allclose(mesh.face_areas.sum(), 2.0 * 2.5, rtol=1e-12)


@pytest.mark.parametrize("subdivisions, max_degrees", [(2, 1.5), (3, 0.75), (4, 0.4)])
def test_icosphere_vertex_normals_are_nearly_radial(subdivisions, max_degrees):
    ico = trimesh.creation.icosphere(subdivisions=subdivisions, radius=2.5)
    mesh = Mesh(ico.vertices, ico.faces)
    radial = unitize(np.asarray(ico.vertices))
    cos = np.einsum("ij,ij->i", mesh.vertex_normals, radial)
    angle = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
    assert angle.max() < max_degrees  # outward and within the stated angle of the radius
    np.testing.assert_allclose(np.linalg.norm(mesh.vertex_normals, axis=1), 1.0, rtol=0, atol=1e-14)


def test_area_weighting_differs_from_averaging_unit_normals():
    # Two faces on edge (0, 1): a big one in z = 0 (cross (0, 0, 4)) and a small tilted one
    # (cross (0, 1, 1)). Vertices 0 and 1 see both.
    V = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 4.0, 0.0], [0.0, -1.0, 1.0]])
    F = np.array([[0, 1, 2], [1, 0, 3]])
    mesh = Mesh(V, F)
    area_weighted = np.array([0.0, 1.0, 5.0]) / np.sqrt(26.0)
    unit_average = unitize(np.array([[0.0, 0.0, 1.0]]) + np.array([[0.0, 1.0, 1.0]]) / np.sqrt(2.0))[0]
    assert np.linalg.norm(area_weighted - unit_average) > 0.1  # the two rules really differ here
    np.testing.assert_allclose(mesh.vertex_normals[0], area_weighted, rtol=0, atol=1e-15)
    np.testing.assert_allclose(mesh.vertex_normals[1], area_weighted, rtol=0, atol=1e-15)
    np.testing.assert_allclose(mesh.vertex_normals[2], [0.0, 0.0, 1.0], rtol=0, atol=1e-15)
    np.testing.assert_allclose(mesh.vertex_normals[3], [0.0, 1.0 / np.sqrt(2), 1.0 / np.sqrt(2)], rtol=0, atol=1e-15)
    np.testing.assert_allclose(mesh.face_areas, [2.0, np.sqrt(2.0) / 2.0], rtol=1e-15)


def test_zero_area_face_has_zero_normal_and_no_nan():
    # Face 1 = (0, 2, 1) has three distinct but collinear corners; vertex 2 lies on it only.
    V = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    F = np.array([[0, 1, 3], [0, 2, 1]])
    mesh = Mesh(V, F)
    np.testing.assert_array_equal(mesh.face_normals, [[0.0, 0.0, 1.0], [0.0, 0.0, 0.0]])
    np.testing.assert_array_equal(mesh.face_areas, [0.5, 0.0])
    np.testing.assert_array_equal(mesh.vertex_normals, [[0, 0, 1], [0, 0, 1], [0, 0, 0], [0, 0, 1]])
    stats = mesh.statistics()
    assert stats["zero_area_faces"] == 1
    assert stats["surface_area"] == 0.5
    for arr in (mesh.vertex_normals, mesh.face_normals, mesh.face_areas):
        assert np.isfinite(arr).all()
    assert all(np.isfinite(v) for v in stats.values())


def test_isolated_vertex_has_zero_normal_and_empty_neighbourhoods(tetrahedron):
    V, F = tetrahedron
    V = np.vstack([V, [[3.0, -2.0, 7.0]]])  # vertex 4 is in no face
    mesh = Mesh(V, F)
    np.testing.assert_array_equal(mesh.vertex_normals[4], [0.0, 0.0, 0.0])
    np.testing.assert_allclose(np.linalg.norm(mesh.vertex_normals[:4], axis=1), 1.0, rtol=0, atol=1e-15)
    for adj in (mesh.vertex_faces, mesh.vertex_neighbors, mesh.two_ring_faces):
        assert len(adj[4]) == 0
    assert mesh.statistics()["unreferenced_vertices"] == 1
    assert mesh.statistics()["euler_characteristic"] == 2  # counted over referenced vertices
    np.testing.assert_array_equal(mesh.bounds, [[0.0, -2.0, 0.0], [3.0, 1.0, 7.0]])


def test_tetrahedron_normals_point_outward(tetrahedron):
    V, F = tetrahedron
    mesh = Mesh(V, F)
    expected_fn = np.array([[0, 0, -1], [0, -1, 0], [-1, 0, 0], [1, 1, 1]]) / np.array([[1], [1], [1], [np.sqrt(3)]])
    np.testing.assert_allclose(mesh.face_normals, expected_fn, rtol=0, atol=1e-15)
    np.testing.assert_allclose(mesh.vertex_normals[0], -np.ones(3) / np.sqrt(3), rtol=0, atol=1e-15)


# --------------------------------------------------------------------------------------------------
# bounds, diagonal, statistics
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", SMALL_REAL + [OPEN_REAL])
def test_bounds_and_diagonal_match_numpy(real_mesh, name):
    mesh = real_mesh(name)
    V = mesh.vertices
    assert mesh.bounds.shape == (2, 3) and mesh.bounds.dtype == np.float64
    np.testing.assert_array_equal(mesh.bounds[0], V.min(axis=0))
    np.testing.assert_array_equal(mesh.bounds[1], V.max(axis=0))
    np.testing.assert_allclose(mesh.diagonal, np.linalg.norm(V.max(axis=0) - V.min(axis=0)), rtol=1e-15)


def test_bounds_is_a_new_array_each_time(tetrahedron):
    mesh = Mesh(*tetrahedron)
    b = mesh.bounds
    b[:] = 42.0
    np.testing.assert_array_equal(mesh.bounds, [[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]])
    assert mesh.diagonal == pytest.approx(np.sqrt(3.0), rel=1e-15)


def test_tetrahedron_statistics_by_hand(tetrahedron):
    stats = Mesh(*tetrahedron).statistics()
    assert set(stats) == {"vertices", "faces", "edges", "boundary_edges", "unreferenced_vertices", "zero_area_faces",
                          "euler_characteristic", "surface_area", "min_edge_length", "mean_edge_length",
                          "max_edge_length"}
    assert (stats["vertices"], stats["edges"], stats["faces"]) == (4, 6, 4)
    assert stats["euler_characteristic"] == 2
    assert stats["boundary_edges"] == stats["unreferenced_vertices"] == stats["zero_area_faces"] == 0
    assert stats["surface_area"] == pytest.approx(1.5 + np.sqrt(3.0) / 2.0, rel=1e-15)
    assert stats["min_edge_length"] == pytest.approx(1.0, rel=1e-15)
    assert stats["max_edge_length"] == pytest.approx(np.sqrt(2.0), rel=1e-15)
    assert stats["mean_edge_length"] == pytest.approx((3.0 + 3.0 * np.sqrt(2.0)) / 6.0, rel=1e-15)


def test_sample_mesh_statistics(sample_mesh):
    stats = sample_mesh.statistics()
    assert (stats["vertices"], stats["faces"]) == (2930, 5856)
    assert stats["edges"] == 3 * 5856 // 2  # closed: every edge has two faces
    assert stats["boundary_edges"] == 0
    assert stats["unreferenced_vertices"] == 0
    assert stats["euler_characteristic"] == 2  # genus 0
    assert (sample_mesh.n_vertices, sample_mesh.n_faces) == (2930, 5856)


@pytest.mark.parametrize(
    "name, euler, boundary_edges, unreferenced",
    [("spot_2930.ply", 2, 0, 0), ("feline_49864.ply", -2, 0, 0), (OPEN_REAL, -3, 223, 1113)],
)
def test_real_mesh_statistics_vs_brute_force(real_mesh, name, euler, boundary_edges, unreferenced):
    mesh = real_mesh(name)
    stats = mesh.statistics()
    V, F = mesh.vertices, mesh.faces
    undirected = np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
    edges, uses = np.unique(undirected, axis=0, return_counts=True)
    lengths = np.linalg.norm(V[edges[:, 0]] - V[edges[:, 1]], axis=1)
    tm = trimesh.Trimesh(V, F, process=False)

    assert stats["edges"] == len(edges) == len(tm.edges_unique)
    assert stats["boundary_edges"] == np.count_nonzero(uses == 1) == boundary_edges
    assert stats["unreferenced_vertices"] == mesh.n_vertices - len(np.unique(F)) == unreferenced
    assert stats["euler_characteristic"] == len(np.unique(F)) - len(edges) + len(F) == euler
    assert stats["zero_area_faces"] == np.count_nonzero(mesh.face_areas == 0.0)
    assert stats["surface_area"] == pytest.approx(tm.area, rel=1e-12)
    assert stats["min_edge_length"] == pytest.approx(lengths.min(), rel=1e-12)
    assert stats["max_edge_length"] == pytest.approx(lengths.max(), rel=1e-12)
    assert stats["mean_edge_length"] == pytest.approx(lengths.mean(), rel=1e-12)


def count_boundary_loops(F: np.ndarray) -> int:
    """Connected components of the edges used by a single face (union-find)."""
    undirected = np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
    edges, uses = np.unique(undirected, axis=0, return_counts=True)
    parent: dict[int, int] = {}

    def find(x: int) -> int:
        while parent.setdefault(x, x) != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for a, b in edges[uses == 1].tolist():
        parent[find(a)] = find(b)
    return len({find(x) for x in parent})


def test_open_bunny_has_five_holes_and_genus_zero(real_mesh):
    mesh = real_mesh(OPEN_REAL)
    holes = count_boundary_loops(mesh.faces)
    assert holes == 5
    # Euler characteristic of a connected orientable surface: 2 - 2 * genus - holes.
    assert mesh.statistics()["euler_characteristic"] == 2 - 2 * 0 - holes


# --------------------------------------------------------------------------------------------------
# neighbourhoods
# --------------------------------------------------------------------------------------------------


def test_neighbourhoods_of_two_triangles_by_hand():
    V = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]])
    mesh = Mesh(V, [[0, 1, 2], [0, 2, 3]])
    assert [mesh.vertex_faces[v].tolist() for v in range(4)] == [[0, 1], [0], [0, 1], [1]]
    assert [mesh.vertex_neighbors[v].tolist() for v in range(4)] == [[1, 2, 3], [0, 2], [0, 1, 3], [0, 2]]
    assert [mesh.two_ring_faces[v].tolist() for v in range(4)] == [[0, 1]] * 4
    np.testing.assert_array_equal(mesh.triangle_triangle_adjacency, [[-1, -1, 1], [0, -1, -1]])


def test_two_ring_reaches_beyond_one_ring():
    # A strip of 4 triangles: vertex 0 touches face 0 only; its neighbours 1 and 2 reach faces 1 and 2.
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [0, 2, 0], [1, 2, 0]], dtype=float)
    F = np.array([[0, 1, 2], [1, 3, 2], [2, 3, 4], [3, 5, 4]])
    mesh = Mesh(V, F)
    assert mesh.vertex_faces[0].tolist() == [0]
    assert mesh.two_ring_faces[0].tolist() == [0, 1, 2]
    assert mesh.two_ring_faces[5].tolist() == [1, 2, 3]


@pytest.mark.parametrize("name", ["sample", OPEN_REAL])
def test_neighbourhoods_match_brute_force(real_mesh, name):
    mesh = real_mesh(name)
    expected = brute_force_neighbourhoods(mesh.n_vertices, mesh.faces)
    for adj, rows in zip((mesh.vertex_faces, mesh.vertex_neighbors, mesh.two_ring_faces), expected):
        offsets, indices = csr_of(rows)
        assert len(adj) == mesh.n_vertices
        assert adj.offsets.dtype == np.int32 and adj.indices.dtype == np.int32
        np.testing.assert_array_equal(adj.offsets, offsets)
        np.testing.assert_array_equal(adj.indices, indices)
        for v in (0, 1, mesh.n_vertices // 2, mesh.n_vertices - 1):
            assert adj[v].tolist() == sorted(rows[v])


@pytest.mark.parametrize("name", ["sample", OPEN_REAL])
def test_face_adjacency_matches_edge_dictionary(real_mesh, name):
    mesh = real_mesh(name)
    adj = mesh.triangle_triangle_adjacency
    assert adj.shape == (mesh.n_faces, 3) and adj.dtype == np.int32
    np.testing.assert_array_equal(adj, brute_force_face_adjacency(mesh.faces))
    # Symmetry: the face across is adjacent back.
    f, i = np.nonzero(adj >= 0)
    assert (adj[adj[f, i]] == f[:, None]).any(axis=1).all()


def test_open_mesh_boundary_edges_are_minus_one(real_mesh):
    mesh = real_mesh(OPEN_REAL)
    adj = mesh.triangle_triangle_adjacency
    assert np.count_nonzero(adj == -1) == 223
    assert np.count_nonzero(adj == -1) == mesh.statistics()["boundary_edges"]
    directed = {(a, b) for a, b, c in mesh.faces.tolist() for a, b in ((a, b), (b, c), (c, a))}
    for f, i in zip(*np.nonzero(adj == -1)):
        a, b = mesh.faces[f, i], mesh.faces[f, (i + 1) % 3]
        assert (b, a) not in directed


def test_closed_mesh_has_no_boundary(sample_mesh):
    assert (sample_mesh.triangle_triangle_adjacency >= 0).all()


# --------------------------------------------------------------------------------------------------
# input dtypes and memory layouts
# --------------------------------------------------------------------------------------------------

FLOAT_DTYPES = [np.float32, np.float64]
INT_DTYPES = [np.int8, np.int16, np.int32, np.int64, np.uint8, np.uint16, np.uint32, np.uint64]


def packed_field(a: np.ndarray) -> np.ndarray:
    """`a` as an unaligned field of a packed structured array (row stride = itemsize + 1)."""
    dt = np.dtype([("pad", "u1"), ("x", a.dtype, (a.shape[1],))])
    s = np.zeros(len(a), dtype=dt)
    s["x"] = a
    return s["x"]


def strided(a: np.ndarray) -> np.ndarray:
    """`a` as a view with gaps between rows and between columns."""
    big = np.zeros((2 * a.shape[0], 2 * a.shape[1]), dtype=a.dtype)
    big[::2, ::2] = a
    return big[::2, ::2]


LAYOUTS = {
    "C": np.ascontiguousarray,
    "F": np.asfortranarray,
    "strided": strided,
    "negative-strides": lambda a: np.ascontiguousarray(a[::-1, ::-1])[::-1, ::-1],
    "unaligned": packed_field,
}


@pytest.fixture(scope="module")
def reference_small_mesh():
    V, F = small_test_mesh()
    return V, F, Mesh(np.ascontiguousarray(V), np.ascontiguousarray(F, dtype=np.int32))


def assert_same_mesh(a: Mesh, b: Mesh) -> None:
    for prop in ("vertices", "faces", "vertex_normals", "face_normals", "face_areas", "triangle_triangle_adjacency"):
        np.testing.assert_array_equal(getattr(a, prop), getattr(b, prop), err_msg=prop)
    for prop in ("vertex_faces", "vertex_neighbors", "two_ring_faces"):
        np.testing.assert_array_equal(getattr(a, prop).offsets, getattr(b, prop).offsets, err_msg=prop)
        np.testing.assert_array_equal(getattr(a, prop).indices, getattr(b, prop).indices, err_msg=prop)


@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize("int_dtype", INT_DTYPES, ids=lambda t: np.dtype(t).name)
@pytest.mark.parametrize("float_dtype", FLOAT_DTYPES, ids=lambda t: np.dtype(t).name)
def test_every_dtype_and_layout_gives_the_same_mesh(reference_small_mesh, float_dtype, int_dtype, layout):
    V, F, ref = reference_small_mesh
    Vin = LAYOUTS[layout](V.astype(float_dtype))
    Fin = LAYOUTS[layout](F.astype(int_dtype))
    if layout not in ("C", "F"):
        assert not Vin.flags.c_contiguous and not Vin.flags.f_contiguous
    if layout == "F":
        assert Vin.flags.f_contiguous and not Vin.flags.c_contiguous
    if layout == "unaligned" and float_dtype is np.float64:
        assert not Vin.flags.aligned
    mesh = Mesh(Vin, Fin)
    assert mesh.vertices.dtype == np.float64 and mesh.faces.dtype == np.int32
    assert_same_mesh(mesh, ref)


def test_python_lists_give_the_same_mesh(reference_small_mesh):
    V, F, ref = reference_small_mesh
    assert_same_mesh(Mesh(V.tolist(), F.tolist()), ref)


@pytest.mark.parametrize("byteorder", [">", "<"])
def test_explicit_byte_order_gives_the_same_mesh(reference_small_mesh, byteorder):
    V, F, ref = reference_small_mesh
    assert_same_mesh(Mesh(V.astype(byteorder + "f8"), F.astype(byteorder + "i4")), ref)


def test_vertex_and_face_order_are_kept():
    rng = np.random.default_rng(7)
    V0, F0 = small_test_mesh()
    perm_v = rng.permutation(len(V0))
    inv = np.argsort(perm_v)
    V = V0[perm_v]
    F = inv[F0][rng.permutation(len(F0))]
    mesh = Mesh(V, F)
    np.testing.assert_array_equal(mesh.vertices, V)
    np.testing.assert_array_equal(mesh.faces, F)


@pytest.mark.parametrize("layout", ["C", "F", "strided"])
def test_input_arrays_are_not_modified(layout):
    V, F = small_test_mesh()
    Vin = LAYOUTS[layout](V.astype(np.float32))
    Fin = LAYOUTS[layout](F.astype(np.int64))
    V_before, F_before = Vin.copy(), Fin.copy()
    flags_before = (Vin.flags.writeable, Fin.flags.writeable)
    mesh = Mesh(Vin, Fin)
    _ = (mesh.vertex_normals, mesh.two_ring_faces.indices, mesh.statistics(), mesh.bounds)
    np.testing.assert_array_equal(Vin, V_before)
    np.testing.assert_array_equal(Fin, F_before)
    assert (Vin.flags.writeable, Fin.flags.writeable) == flags_before


def test_readonly_inputs_are_accepted(reference_small_mesh):
    V, F, ref = reference_small_mesh
    V, F = V.copy(), F.copy()
    V.flags.writeable = False
    F.flags.writeable = False
    assert_same_mesh(Mesh(V, F), ref)


def test_from_trimesh_equals_mesh_from_arrays():
    tm = trimesh.creation.icosphere(subdivisions=2)
    a = Mesh.from_trimesh(tm)
    b = Mesh(tm.vertices, tm.faces)
    assert_same_mesh(a, b)
    np.testing.assert_array_equal(a.vertices, tm.vertices)
    np.testing.assert_array_equal(a.faces, tm.faces)


def test_from_trimesh_accepts_any_object_with_vertices_and_faces(tetrahedron):
    V, F = tetrahedron
    assert_same_mesh(Mesh.from_trimesh(SimpleNamespace(vertices=V, faces=F)), Mesh(V, F))
    with pytest.raises(AttributeError):
        Mesh.from_trimesh(SimpleNamespace(vertices=V))


# --------------------------------------------------------------------------------------------------
# zero-copy, read-only views
# --------------------------------------------------------------------------------------------------

ARRAY_PROPERTIES = {
    # name: (dtype, shape given (n_vertices, n_faces))
    "vertices": (np.float64, lambda nv, nf: (nv, 3)),
    "faces": (np.int32, lambda nv, nf: (nf, 3)),
    "vertex_normals": (np.float64, lambda nv, nf: (nv, 3)),
    "face_normals": (np.float64, lambda nv, nf: (nf, 3)),
    "face_areas": (np.float64, lambda nv, nf: (nf,)),
    "triangle_triangle_adjacency": (np.int32, lambda nv, nf: (nf, 3)),
}
ADJACENCIES = ["vertex_faces", "vertex_neighbors", "two_ring_faces"]


def fresh_mesh() -> Mesh:
    V, F = small_test_mesh()
    return Mesh(V, F)


@pytest.mark.parametrize("prop", ARRAY_PROPERTIES)
def test_array_property_is_a_readonly_view_owned_by_the_mesh(prop):
    mesh = fresh_mesh()
    dtype, shape = ARRAY_PROPERTIES[prop]
    a, b = getattr(mesh, prop), getattr(mesh, prop)
    assert a.dtype == dtype and a.shape == shape(mesh.n_vertices, mesh.n_faces)
    assert a.base is mesh and b.base is mesh
    assert np.shares_memory(a, b)
    assert a.ctypes.data == b.ctypes.data
    assert not a.flags.writeable and not a.flags.owndata
    with pytest.raises(ValueError, match="read-only"):
        a[0] = 0
    with pytest.raises(ValueError):
        a.flags.writeable = True


@pytest.mark.parametrize("prop", ARRAY_PROPERTIES)
def test_array_view_outlives_the_mesh(prop):
    mesh = fresh_mesh()
    view = getattr(mesh, prop)
    saved = view.copy()
    del mesh
    gc.collect()
    scribble = [np.full(4096, -1.0) for _ in range(64)]  # reuse freed memory, if any was freed
    np.testing.assert_array_equal(view, saved)
    assert isinstance(view.base, Mesh)
    del scribble


@pytest.mark.parametrize("field", ["offsets", "indices"])
@pytest.mark.parametrize("prop", ADJACENCIES)
def test_adjacency_arrays_are_readonly_views(prop, field):
    mesh = fresh_mesh()
    adj = getattr(mesh, prop)
    a, b = getattr(adj, field), getattr(adj, field)
    assert isinstance(adj, jndmesh.Adjacency)
    assert a.dtype == np.int32 and a.ndim == 1
    assert a.base is adj and np.shares_memory(a, b)
    assert not a.flags.writeable
    with pytest.raises(ValueError, match="read-only"):
        a[0] = 1
    row = adj[0]
    assert row.dtype == np.int32 and row.base is adj and not row.flags.writeable
    assert np.shares_memory(row, adj.indices)
    if field == "offsets":
        assert len(a) == len(adj) + 1 == mesh.n_vertices + 1
        assert a[0] == 0 and a[-1] == len(adj.indices) and (np.diff(a) >= 0).all()


@pytest.mark.parametrize("prop", ADJACENCIES)
def test_adjacency_views_outlive_the_mesh(prop):
    mesh = fresh_mesh()
    adj = getattr(mesh, prop)
    offsets, indices, row = adj.offsets, adj.indices, adj[3]
    saved = (offsets.copy(), indices.copy(), row.copy())
    del mesh, adj
    gc.collect()
    scribble = [np.full(4096, -1, dtype=np.int32) for _ in range(64)]
    for view, copy_ in zip((offsets, indices, row), saved):
        np.testing.assert_array_equal(view, copy_)
    del scribble


def test_adjacency_object_keeps_the_mesh_alive():
    adj = fresh_mesh().two_ring_faces  # the only reference to the mesh is held by adj
    gc.collect()
    V, F = small_test_mesh()
    expected = brute_force_neighbourhoods(len(V), F)[2]
    assert [adj[v].tolist() for v in range(len(adj))] == [sorted(r) for r in expected]


def large_vertex_array(n: int = 300_000) -> np.ndarray:
    return np.random.default_rng(3).uniform(-1.0, 1.0, (n, 3))


TETRA_FACES = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]], dtype=np.int32)


def traced_peak(fn) -> int:
    """Peak bytes traced by tracemalloc (NumPy reports its buffers there) while running fn()."""
    gc.collect()
    tracemalloc.start()
    try:
        fn()
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


@pytest.mark.parametrize(
    "make",
    [
        pytest.param(lambda V: np.ascontiguousarray(V), id="float64-C"),
        pytest.param(lambda V: np.asfortranarray(V, dtype=np.float32), id="float32-F"),
        pytest.param(lambda V: strided(V.astype(np.float32)), id="float32-strided"),
    ],
)
def test_construction_makes_no_intermediate_copy_of_vertices(make):
    # 300k vertices, 4 faces: all but 4 vertices unreferenced, so construction is quick, but a copy
    # of the coordinates would still be the size of the input.
    V = make(large_vertex_array())
    peak = traced_peak(lambda: Mesh(V, TETRA_FACES))
    assert peak < 0.1 * V.nbytes, f"{peak} bytes traced while reading {V.nbytes} bytes of vertices"


def test_construction_makes_no_intermediate_copy_of_faces():
    V, F = plane_grid(250, 250)
    F = np.asfortranarray(F, dtype=np.int64)
    peak = traced_peak(lambda: Mesh(V, F))
    assert peak < 0.1 * F.nbytes, f"{peak} bytes traced while reading {F.nbytes} bytes of faces"


def test_tracemalloc_does_see_a_numpy_copy():
    """Control for the two tests above: a documented conversion (non-native byte order) is traced."""
    swapped = large_vertex_array().astype(np.dtype(np.float64).newbyteorder())
    peak = traced_peak(lambda: Mesh(swapped, TETRA_FACES))
    assert peak >= swapped.nbytes


# --------------------------------------------------------------------------------------------------
# threads
# --------------------------------------------------------------------------------------------------


def test_thread_count_setting(restore_threads):
    jndmesh.set_num_threads(3)
    assert jndmesh.num_threads() == (3 if jndmesh.has_openmp() else 1)
    jndmesh.set_num_threads(0)
    assert jndmesh.num_threads() >= 1
    assert isinstance(jndmesh.has_openmp(), bool)


@pytest.mark.parametrize("name", ["sample", OPEN_REAL])
def test_results_are_bit_identical_for_1_and_2_threads(real_path, restore_threads, name):
    path = real_path(name)
    built = {}
    for n in (1, 2):
        jndmesh.set_num_threads(n)
        assert jndmesh.num_threads() == (n if jndmesh.has_openmp() else 1)
        built[n] = Mesh.load(path)
    one, two = built[1], built[2]
    for prop in ("vertex_normals", "face_normals", "face_areas", "triangle_triangle_adjacency"):
        assert getattr(one, prop).tobytes() == getattr(two, prop).tobytes(), prop
    for prop in ADJACENCIES:
        assert getattr(one, prop).offsets.tobytes() == getattr(two, prop).offsets.tobytes(), prop
        assert getattr(one, prop).indices.tobytes() == getattr(two, prop).indices.tobytes(), prop
    assert one.statistics() == two.statistics()


# --------------------------------------------------------------------------------------------------
# pickling, copying, repr
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("protocol", range(2, pickle.HIGHEST_PROTOCOL + 1))
def test_pickle_round_trip(protocol, tetrahedron):
    V, F = tetrahedron
    mesh = Mesh(np.vstack([V, [[9.0, 9.0, 9.0]]]), F)  # with an unreferenced vertex
    restored = pickle.loads(pickle.dumps(mesh, protocol=protocol))
    assert isinstance(restored, Mesh) and restored is not mesh
    assert_same_mesh(restored, mesh)
    assert restored.statistics() == mesh.statistics()
    assert restored.vertices.base is restored


def test_pickle_round_trip_of_real_mesh_is_exact(sample_mesh):
    restored = pickle.loads(pickle.dumps(sample_mesh))
    assert_same_mesh(restored, sample_mesh)
    assert restored.vertex_normals.tobytes() == sample_mesh.vertex_normals.tobytes()


@pytest.mark.parametrize("copier", [copy.copy, copy.deepcopy])
def test_copy_gives_an_equal_mesh(copier, sample_mesh):
    assert_same_mesh(copier(sample_mesh), sample_mesh)


def test_repr(tetrahedron, sample_mesh):
    assert repr(Mesh(*tetrahedron)) == "<jndmesh.Mesh: 4 vertices, 4 faces>"
    assert repr(sample_mesh) == "<jndmesh.Mesh: 2930 vertices, 5856 faces>"
    assert repr(Mesh(*tetrahedron).vertex_faces) == "<jndmesh.Adjacency: 4 rows, 12 entries>"


# --------------------------------------------------------------------------------------------------
# the real-mesh fixture itself: skip locally, fail under CI
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("ci, outcome", [(None, "1 skipped"), ("true", "1 failed")])
def test_missing_real_meshes_skip_locally_and_fail_under_ci(tmp_path, ci, outcome):
    env = {k: v for k, v in os.environ.items() if k not in ("CI", "PYTEST_ADDOPTS")}
    env["JNDMESH_MESHES"] = str(tmp_path / "no-such-folder")
    if ci is not None:
        env["CI"] = ci
    proc = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-rsf", "-p", "no:cacheprovider", f"{__file__}::test_open_mesh_boundary_edges_are_minus_one"],
        capture_output=True, text=True, env=env, cwd=tmp_path, timeout=120)
    assert outcome in proc.stdout, proc.stdout + proc.stderr
    assert "no-such-folder" in proc.stdout


def test_renamed_fields_keep_their_old_names_deprecated(sample_mesh):
    """face_adjacency (trimesh's name for another layout) is triangle_triangle_adjacency (libigl's), and an
    analysis' threshold (a contrast, beside JndResult.threshold, a distance) is contrast_threshold: the old
    names still work, with a DeprecationWarning naming the new one."""
    with pytest.warns(DeprecationWarning, match="triangle_triangle_adjacency"):
        old = sample_mesh.face_adjacency
    np.testing.assert_array_equal(old, sample_mesh.triangle_triangle_adjacency)
    a = jndmesh.analyze(sample_mesh)
    with pytest.warns(DeprecationWarning, match="contrast_threshold"):
        t = a.threshold
    np.testing.assert_array_equal(t, a.contrast_threshold)
    e = jndmesh.analyze(sample_mesh, jndmesh.Scene(shading="flat"))
    with pytest.warns(DeprecationWarning, match="contrast_threshold"):
        np.testing.assert_array_equal(e.threshold, e.contrast_threshold)
