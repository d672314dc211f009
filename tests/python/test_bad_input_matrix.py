"""The bad-input matrix of issue #8 over the main entry points: each case either works with results free
of NaN, or raises a typed jndmesh error that says what is wrong; nothing crashes."""

from __future__ import annotations

import numpy as np
import pytest

import jndmesh

TET_V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
TET_F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])


def cases():
    yield "single triangle", np.eye(3), np.array([[0, 1, 2]]), "works"
    yield "unreferenced vertex", np.vstack([TET_V, [5, 5, 5]]), TET_F, "works"
    # Two triangles touching at a position held by two vertices (3 duplicates 0).
    yield "duplicate vertices", np.vstack([np.eye(3), [[1, 0, 0], [2, 1, 0], [2, 0, 1]]]), np.array([[0, 1, 2], [3, 4, 5]]), "works"
    yield "zero-area face", np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [1, 1, 0]], float), np.array([[0, 1, 3], [1, 2, 3], [0, 2, 1]]), "either"
    yield "needle face", np.array([[0, 0, 0], [1, 0, 0], [0.5, 1e-12, 0], [0.5, 1, 0]], float), np.array([[0, 2, 1], [0, 1, 3]]), "works"
    yield "open boundary", TET_V, TET_F[:3], "works"
    yield "two components", np.vstack([TET_V, TET_V + 3]), np.vstack([TET_F, TET_F + 4]), "works"
    yield "huge coordinates", TET_V * 1e30, TET_F, "works"
    yield "tiny mesh", TET_V * 1e-9, TET_F, "works"
    yield "empty", np.zeros((0, 3)), np.zeros((0, 3), int), "error"
    yield "NaN coordinate", np.where(np.arange(12).reshape(4, 3) == 4, np.nan, TET_V), TET_F, "error"
    yield "inf coordinate", np.where(np.arange(12).reshape(4, 3) == 4, np.inf, TET_V), TET_F, "error"
    yield "index out of range", TET_V, np.array([[0, 1, 7]]), "error"
    yield "negative index", TET_V, np.array([[0, 1, -1]]), "error"
    yield "repeated corner", TET_V, np.array([[0, 1, 1]]), "error"
    yield "non-manifold edge", np.vstack([TET_V, [[1, 1, 1]]]), np.vstack([TET_F, [[0, 1, 4]]]), "error"
    yield "inconsistent winding", TET_V, np.vstack([TET_F[:1], TET_F[1:2, ::-1]]), "error"
    bow = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]], float)
    # Two fans meeting at vertex 0 on the boundary (a bow-tie): accepted today (OpenMesh represents it);
    # the results must then be finite.
    yield "bow-tie vertex", bow, np.array([[0, 1, 2], [0, 3, 4]]), "either"
    yield "wrong shape", np.zeros((4, 2)), TET_F, "error"
    yield "float faces", TET_V, TET_F.astype(float) + 0.5, "error"


CASES = list(cases())


@pytest.mark.parametrize("name, V, F, expect", CASES, ids=[c[0] for c in CASES])
def test_each_case_works_without_nan_or_raises_a_typed_error(name, V, F, expect):
    try:
        mesh = jndmesh.Mesh(V, F)
    except jndmesh.Error as exc:
        assert expect in ("error", "either"), f"{name}: rejected: {exc}"
        assert str(exc)
        return
    except TypeError as exc:  # wrong dtype reaching pybind11's converter is a TypeError, also typed
        assert expect == "error" and str(exc)
        return
    assert expect in ("works", "either"), f"{name}: accepted, expected an error"
    a = jndmesh.analyze(mesh)
    c = np.asarray(a.contrast)
    assert np.all(np.isfinite(c))
    assert np.all(np.isfinite(np.asarray(a.regularity)))
    t = np.asarray(jndmesh.jnd(mesh).threshold)
    assert np.all(np.isfinite(t)) and np.all(t > 0)
    assert np.all(np.isfinite(jndmesh.roughness(mesh)))
    s = jndmesh.adaptive_subdivide(mesh, max_faces=200)
    assert np.all(np.isfinite(np.asarray(s.mesh.vertices)))
    r = jndmesh.rasterize(mesh, width=40, height=30)
    assert np.all(np.isfinite(r["shading"][r["face"] >= 0]))
    q = jndmesh.select_quantization(mesh, lights=None)
    assert all(np.isfinite(v) for v in q.scores.values())


@pytest.mark.parametrize("content, ext", [
    (b"", ".ply"), (b"ply\nformat ascii 1.0\nelement vertex 3\n", ".ply"), (b"\x00\x01garbage", ".stl"),
    (b"OFF\n3000000000 1 0\n", ".off"), (b"v 0 0 0\nf 1 2 3\n", ".obj"), (b"OM", ".om"), (b"solid x\nfacet", ".stl"),
])
def test_bad_files_raise_mesh_io_or_input_errors(tmp_path, content, ext):
    path = tmp_path / f"bad{ext}"
    path.write_bytes(content)
    with pytest.raises((jndmesh.MeshIOError, jndmesh.InputError, jndmesh.InputIndexError)) as info:
        jndmesh.Mesh.load(path)
    assert "bad" in str(info.value)
