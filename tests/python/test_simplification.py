"""Perceptual simplification (the paper's supplementary, MODEL_NOTES §9) against the original by the
closest-point visibility, and against plain quadric decimation held to the same score."""

from __future__ import annotations

import numpy as np
import pytest

import jndmesh


def smallest_invisible_quadric(mesh, lo, hi):
    """Bisection over face counts for the plain quadric decimation's smallest result with S <= 1
    (S falls as faces are kept; lo visible or equal to ours, hi = the input, invisible)."""
    while hi - lo > max(8, lo // 50):
        mid = (lo + hi) // 2
        if jndmesh.visibility(mesh, jndmesh.quadric_decimate(mesh, mid), probabilities=False).score <= 1.0:
            hi = mid
        else:
            lo = mid
    return hi


@pytest.mark.parametrize("name", ["bimba_2502.ply", "lion_vase_2502.ply"])
def test_simplified_mesh_is_invisible_and_smaller_than_quadric_at_the_same_score(real_mesh, name):
    mesh = real_mesh(name)
    s = jndmesh.simplify(mesh)
    assert s.mesh.n_faces < mesh.n_faces / 3
    # Measured independently of the decimation: closest points on the result, JND along each offset.
    score = jndmesh.visibility(mesh, s.mesh, probabilities=False).score
    assert score == pytest.approx(s.score, rel=1e-12) and score <= 1.0
    st = s.mesh.statistics()
    assert st["boundary_edges"] == 0 and st["euler_characteristic"] == mesh.statistics()["euler_characteristic"]
    plain = smallest_invisible_quadric(mesh, s.mesh.n_faces, mesh.n_faces)
    assert s.mesh.n_faces < plain
    # At our face count the plain decimation is visible.
    assert jndmesh.visibility(mesh, jndmesh.quadric_decimate(mesh, s.mesh.n_faces), probabilities=False).score > 1.0


def test_every_vertex_stays_within_its_jnd_at_margin_one(real_mesh):
    igl = pytest.importorskip("igl")
    mesh = real_mesh("bimba_2502.ply")
    s = jndmesh.simplify(mesh, margin=1.0, verify=False)
    assert np.isnan(s.score) and s.attempts == [1.0]
    d2, _, _ = igl.point_mesh_squared_distance(np.asarray(mesh.vertices), np.asarray(s.mesh.vertices),
                                               np.asarray(s.mesh.faces, dtype=np.int64))
    assert np.all(np.sqrt(d2) <= s.thresholds * (1 + 1e-9))
    # The budget is min(jnd(+n), jnd(-n)).
    n = np.asarray(mesh.vertex_normals)
    up = np.asarray(jndmesh.jnd(mesh, direction=n).threshold)
    down = np.asarray(jndmesh.jnd(mesh, direction=-n).threshold)
    np.testing.assert_array_equal(s.thresholds, np.minimum(up, down))


def test_target_faces_and_determinism(real_mesh):
    mesh = real_mesh("bimba_2502.ply")
    a = jndmesh.simplify(mesh, target_faces=3000)
    assert a.mesh.n_faces == 3000 and a.score <= 1.0
    b = jndmesh.simplify(mesh, target_faces=3000)
    np.testing.assert_array_equal(a.mesh.vertices, b.mesh.vertices)
    np.testing.assert_array_equal(a.mesh.faces, b.mesh.faces)
    # A target below what the JND allows stops at the JND, not at the target.
    c = jndmesh.simplify(mesh, target_faces=10, margin=1.0, verify=False)
    assert c.mesh.n_faces > 10


def test_bad_input_raises(real_mesh):
    mesh = real_mesh("bimba_2502.ply")
    with pytest.raises(jndmesh.InputError, match="target_faces"):
        jndmesh.simplify(mesh, target_faces=0)
    with pytest.raises(jndmesh.InputError, match="one JND per vertex"):
        jndmesh._core.simplify(mesh, np.ones(3), 0, 1.0, 90.0)
    with pytest.raises(jndmesh.InputError, match="margin"):
        jndmesh._core.simplify(mesh, np.ones(mesh.n_vertices), 0, -1.0, 90.0)
    with pytest.raises(jndmesh.InputError, match="target_faces"):
        jndmesh.quadric_decimate(mesh, 0)
