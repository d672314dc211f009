"""Invalid input to jndmesh.Mesh(...) and friends: each case raises the documented exception type,
with a message naming the problem, and never crashes the interpreter."""

from __future__ import annotations

import numpy as np
import pytest

import jndmesh
from jndmesh import Mesh

# Closed unit right tetrahedron, outward orientation.
V = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]], dtype=np.int32)


def with_value(a: np.ndarray, index, value, dtype=None) -> np.ndarray:
    out = a.astype(dtype if dtype is not None else a.dtype, copy=True)
    out[index] = value
    return out


def test_exception_hierarchy():
    assert issubclass(jndmesh.InputError, jndmesh.Error) and issubclass(jndmesh.InputError, ValueError)
    assert issubclass(jndmesh.InputIndexError, jndmesh.Error) and issubclass(jndmesh.InputIndexError, IndexError)
    assert issubclass(jndmesh.MeshIOError, jndmesh.Error) and issubclass(jndmesh.MeshIOError, OSError)
    assert issubclass(jndmesh.Error, Exception)
    assert not issubclass(jndmesh.InputError, IndexError)


def test_valid_tetrahedron_is_accepted():
    assert Mesh(V, F).n_faces == 4


# --------------------------------------------------------------------------------------------------
# shapes and dtypes
# --------------------------------------------------------------------------------------------------

BAD_SHAPES = {
    "vertices (N, 2)": (V[:, :2], F, r"vertices must have shape \(N, 3\), got \(4, 2\)"),
    "vertices (N, 4)": (np.hstack([V, V[:, :1]]), F, r"vertices must have shape \(N, 3\), got \(4, 4\)"),
    "vertices 1-D": (V.ravel(), F, r"vertices must be a 2-D array.*got shape \(12,\)"),
    "vertices 3-D": (V[None], F, r"vertices must be a 2-D array.*got shape \(1, 4, 3\)"),
    "vertices scalar": (1.0, F, r"vertices must be a 2-D array.*got shape \(\)"),
    "vertices ragged list": ([[0.0, 0.0, 0.0], [1.0, 0.0]], F, r"vertices is not array-like"),
    "faces (M, 2)": (V, F[:, :2], r"faces must have shape \(M, 3\).*got \(4, 2\)"),
    "faces quads (M, 4)": (V, np.hstack([F, F[:, :1]]), r"faces must have shape \(M, 3\) \(triangles only"),
    "faces 1-D": (V, F.ravel(), r"faces must be a 2-D array.*got shape \(12,\)"),
    "empty vertices": (np.zeros((0, 3)), F, r"empty mesh: vertices has no rows"),
    "empty faces": (V, np.zeros((0, 3), dtype=np.int32), r"empty mesh: faces has no rows"),
}


@pytest.mark.parametrize("vertices, faces, message", BAD_SHAPES.values(), ids=BAD_SHAPES.keys())
def test_bad_shape_raises_input_error(vertices, faces, message):
    with pytest.raises(jndmesh.InputError, match=message):
        Mesh(vertices, faces)


@pytest.mark.parametrize(
    "dtype, message",
    [
        (np.int32, r"vertices must be float32 or float64, got int32"),
        (np.int64, r"vertices must be float32 or float64, got int64"),
        (np.uint8, r"vertices must be float32 or float64, got uint8"),
        (np.bool_, r"vertices has dtype bool"),
        (np.complex128, r"vertices has dtype complex128"),
        (np.float16, r"vertices has dtype float16"),
        (object, r"vertices has dtype object"),
        (np.longdouble, r"vertices has dtype (float128|longdouble)"),
    ],
    ids=lambda x: np.dtype(x).name if not isinstance(x, str) else None,
)
def test_bad_vertex_dtype_raises_input_error(dtype, message):
    if dtype is np.longdouble and np.dtype(np.longdouble).itemsize == 8:
        pytest.skip("long double is float64 on this platform")
    with pytest.raises(jndmesh.InputError, match=message):
        Mesh(V.astype(dtype), F)


@pytest.mark.parametrize(
    "dtype, message",
    [
        (np.float32, r"faces must be an integer array, got float32"),
        (np.float64, r"faces must be an integer array, got float64"),
        (np.bool_, r"faces has dtype bool"),
        (np.complex64, r"faces has dtype complex64"),
        (object, r"faces has dtype object"),
    ],
    ids=lambda x: np.dtype(x).name if not isinstance(x, str) else None,
)
def test_bad_face_dtype_raises_input_error(dtype, message):
    with pytest.raises(jndmesh.InputError, match=message):
        Mesh(V, F.astype(dtype))


def test_integer_python_lists_are_not_taken_as_coordinates():
    # A list of ints becomes an int64 array, which is not a coordinate type.
    with pytest.raises(jndmesh.InputError, match="vertices must be float32 or float64, got int64"):
        Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])


# --------------------------------------------------------------------------------------------------
# coordinate values
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf], ids=["nan", "inf", "-inf"])
@pytest.mark.parametrize("dtype", [np.float32, np.float64], ids=["float32", "float64"])
@pytest.mark.parametrize("vertex", [0, 2, 3])
def test_non_finite_coordinate_raises_input_error_naming_the_vertex(value, dtype, vertex):
    bad = with_value(V, (vertex, 1), value, dtype)
    with pytest.raises(jndmesh.InputError, match=rf"vertex {vertex} has a non-finite coordinate"):
        Mesh(bad, F)


def test_non_finite_unreferenced_vertex_is_rejected_too():
    bad = np.vstack([V, [[0.0, np.nan, 0.0]]])
    with pytest.raises(jndmesh.InputError, match=r"vertex 4 has a non-finite coordinate"):
        Mesh(bad, F)


# --------------------------------------------------------------------------------------------------
# face indices
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "dtype, value, shown",
    [
        (np.int32, 4, "4"),  # == N
        (np.int32, 1000, "1000"),
        (np.int32, -1, "-1"),
        (np.int8, -128, "-128"),
        (np.int64, 2**32 + 1, str(2**32 + 1)),  # would wrap to 1 when narrowed to int32
        (np.int64, 2**31, str(2**31)),  # would wrap to -2^31
        (np.int64, -(2**32) + 2, str(-(2**32) + 2)),  # would wrap to 2
        (np.uint32, 2**32 - 1, str(2**32 - 1)),  # would wrap to -1
        (np.uint64, 2**32 + 2, str(2**32 + 2)),
        (np.uint64, 2**63 + 5, "index above 2\\^63 - 1"),  # would wrap to a negative int64
        (np.uint64, 2**64 - 1, "index above 2\\^63 - 1"),
    ],
    ids=lambda x: str(x) if not isinstance(x, type) else np.dtype(x).name,
)
def test_face_index_out_of_range_raises_input_index_error(dtype, value, shown):
    bad = with_value(F, (2, 1), value, dtype)
    with pytest.raises(jndmesh.InputIndexError, match=rf"face 2 refers to vertex {shown}, but the mesh has 4 vertices"):
        Mesh(V, bad)


def test_face_index_error_is_an_index_error():
    with pytest.raises(IndexError):
        Mesh(V, with_value(F, (0, 0), 7))


@pytest.mark.parametrize("face", [[0, 0, 1], [0, 1, 1], [1, 0, 1], [2, 2, 2]])
def test_face_repeating_a_vertex_raises_input_error(face):
    faces = np.vstack([F, [face]])
    with pytest.raises(jndmesh.InputError, match=r"face 4 \(.*\) repeats a vertex"):
        Mesh(V, faces)


# --------------------------------------------------------------------------------------------------
# topology
# --------------------------------------------------------------------------------------------------


def test_edge_shared_by_three_faces_raises_input_error():
    verts = np.random.default_rng(0).uniform(size=(5, 3))
    faces = [[0, 1, 2], [1, 0, 3], [0, 1, 4]]  # edge {0, 1} in three faces
    with pytest.raises(jndmesh.InputError, match=r"faces 0 and 2 both use the edge 0 -> 1.*non-manifold"):
        Mesh(verts, faces)


def test_inconsistent_orientation_raises_input_error():
    verts = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, -1.0, 0.0]])
    faces = [[0, 1, 2], [0, 1, 3]]  # both use the directed edge 0 -> 1
    with pytest.raises(jndmesh.InputError, match=r"both use the edge 0 -> 1 in the same direction"):
        Mesh(verts, faces)


def test_flipped_face_in_closed_mesh_raises_input_error():
    flipped = F.copy()
    flipped[3] = flipped[3, ::-1]
    with pytest.raises(jndmesh.InputError, match=r"orientation of the faces is inconsistent"):
        Mesh(V, flipped)


def test_two_tetrahedra_sharing_one_vertex_raise_input_error():
    # Second tetrahedron: vertex 0 shared, the others copied and moved away.
    verts = np.vstack([V, V[1:] + 5.0])
    second = np.where(F == 0, 0, F + 3)
    with pytest.raises(jndmesh.InputError, match=r"vertex 0 is non-manifold: its faces form 2 fans, one of them closed"):
        Mesh(verts, np.vstack([F, second]))


def test_rejected_mesh_prints_nothing(capfd):
    """The exception carries the whole story; nothing (e.g. OpenMesh's "complex vertex" complaint)
    should be printed to the console, as Mesh.load already guarantees for OpenMesh's readers."""
    verts = np.vstack([V, V[1:] + 5.0])
    with pytest.raises(jndmesh.InputError, match="non-manifold"):
        Mesh(verts, np.vstack([F, np.where(F == 0, 0, F + 3)]))
    out, err = capfd.readouterr()
    assert (out, err) == ("", "")


def test_validation_order_shape_before_content():
    # A NaN in a wrongly shaped array reports the shape.
    with pytest.raises(jndmesh.InputError, match="shape"):
        Mesh(np.full((4, 2), np.nan), F)


# --------------------------------------------------------------------------------------------------
# Adjacency indexing, thread count
# --------------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def tetra_mesh():
    return Mesh(V, F)


@pytest.mark.parametrize("prop", ["vertex_faces", "vertex_neighbors", "two_ring_faces"])
def test_adjacency_negative_index_counts_from_the_end(tetra_mesh, prop):
    adj = getattr(tetra_mesh, prop)
    assert len(adj) == 4
    for i in range(1, 5):
        np.testing.assert_array_equal(adj[-i], adj[4 - i])


@pytest.mark.parametrize("i", [4, 5, 2**40, -5, -(2**40)])
def test_adjacency_index_out_of_range_raises_index_error(tetra_mesh, i):
    with pytest.raises(IndexError, match=r"out of range for 4 rows"):
        tetra_mesh.vertex_faces[i]


def test_adjacency_index_error_reports_the_index_given():
    """Bug check: the message should name the index the caller passed (-5), not -5 + len."""
    with pytest.raises(jndmesh.InputIndexError, match=r"row -5 out of range for 4 rows"):
        Mesh(V, F).vertex_faces[-5]


def test_adjacency_rejects_non_integer_index(tetra_mesh):
    with pytest.raises(TypeError):
        tetra_mesh.vertex_faces["0"]


@pytest.mark.parametrize("n", [-1, -100])
def test_set_num_threads_rejects_negative_counts(n, restore_threads):
    before = jndmesh.num_threads()
    with pytest.raises(jndmesh.InputError, match=rf"thread count must be >= 0, got {n}"):
        jndmesh.set_num_threads(n)
    assert jndmesh.num_threads() == before


def test_mesh_is_immutable(tetra_mesh):
    for name in ("vertices", "faces", "vertex_normals", "n_vertices", "bounds", "diagonal", "vertex_faces"):
        with pytest.raises(AttributeError):
            setattr(tetra_mesh, name, None)
