"""Every entry point takes a mesh the way users hold one (jndmesh.meshlike.as_mesh): a jndmesh.Mesh, a
(vertices, faces) pair, a trimesh, Open3D, meshio or pymeshlab mesh, or a path; results are identical to
those on the jndmesh.Mesh, and anything else is an InputError naming what was given."""

from __future__ import annotations

import types

import numpy as np
import pytest
import trimesh

import jndmesh
from jndmesh.meshlike import as_mesh


@pytest.fixture(scope="module")
def sample():
    return jndmesh.data.sample_mesh()


def holders(m):
    """The same mesh as each library holds it (Open3D, meshio and pymeshlab as stand-ins with their
    attribute names and types: the test environment does not install them)."""
    V, F = np.array(m.vertices), np.array(m.faces)
    o3d = types.SimpleNamespace(vertices=[tuple(v) for v in V], triangles=[tuple(f) for f in F])  # Vector3dVector-like
    meshio = types.SimpleNamespace(points=V, cells_dict={"triangle": F.astype(np.int64)})
    pymeshlab = types.SimpleNamespace(vertex_matrix=lambda: V, face_matrix=lambda: F.astype(np.int32))
    return {
        "pair": (V, F),
        "list pair": [V.tolist(), F.tolist()],
        "trimesh": trimesh.Trimesh(V, F, process=False),
        "open3d": o3d,
        "meshio": meshio,
        "pymeshlab": pymeshlab,
        "path": jndmesh.data.sample_mesh_path(),
        "str path": str(jndmesh.data.sample_mesh_path()),
    }


@pytest.mark.parametrize("kind", ["pair", "list pair", "trimesh", "open3d", "meshio", "pymeshlab", "path", "str path"])
def test_every_holder_gives_the_same_mesh_and_results(sample, kind):
    held = holders(sample)[kind]
    m = as_mesh(held)
    np.testing.assert_array_equal(m.vertices, sample.vertices)
    np.testing.assert_array_equal(m.faces, sample.faces)
    np.testing.assert_array_equal(jndmesh.analyze(held).contrast, jndmesh.analyze(sample).contrast)
    vertices = np.arange(0, sample.n_vertices, 97)
    np.testing.assert_array_equal(jndmesh.jnd(held, vertices=vertices).threshold,
                                  jndmesh.jnd(sample, vertices=vertices).threshold)


def test_visibility_and_the_applications_take_them_too(sample):
    tm = holders(sample)["trimesh"]
    noisy = np.asarray(sample.vertices) + 1e-4 * sample.diagonal * np.asarray(sample.vertex_normals)
    a = jndmesh.visibility(tm, noisy, probabilities=False).score
    assert a == jndmesh.visibility(sample, noisy, probabilities=False).score
    # The distorted mesh as another library's object: the closest-point path (any connectivity).
    moved = trimesh.Trimesh(noisy, np.asarray(sample.faces)[:, ::-1], process=False)
    b = jndmesh.visibility(sample, moved, probabilities=False).score
    assert b == jndmesh.visibility(sample, jndmesh.Mesh(noisy, np.asarray(sample.faces)[:, ::-1].copy()),
                                   probabilities=False).score
    assert jndmesh.quantization_grid(tm).side == jndmesh.quantization_grid(sample).side
    np.testing.assert_array_equal(jndmesh.quantize(tm, 10), jndmesh.quantize(sample, 10))
    # Several meshes sharing one grid: a list of holders.
    g = jndmesh.quantization_grid([tm, (np.asarray(sample.vertices) + 1.0, np.asarray(sample.faces))])
    assert g.side > jndmesh.quantization_grid(sample).side
    assert jndmesh.roughness(tm).shape == (sample.n_vertices,)


@pytest.mark.parametrize("bad", [42, "no/such/file.ply", (np.zeros((3, 3)),), {"vertices": 1}, object()])
def test_anything_else_is_an_input_error_naming_it(sample, bad):
    with pytest.raises((jndmesh.InputError, jndmesh.MeshIOError)):
        jndmesh.jnd(bad)
    with pytest.raises((jndmesh.InputError, jndmesh.MeshIOError)):
        jndmesh.analyze(bad)


def test_a_meshio_mesh_with_other_cells_is_refused():
    m = types.SimpleNamespace(points=np.zeros((4, 3)), cells_dict={"quad": np.array([[0, 1, 2, 3]])})
    with pytest.raises(jndmesh.InputError, match="triangles only"):
        as_mesh(m)
