"""Draco at the selected quantization level (paper §5.2 with a real encoder): the decoded positions are
checked with visibility, and one bit less is visible."""

from __future__ import annotations

import numpy as np
import pytest

import jndmesh

DracoPy = pytest.importorskip("DracoPy")


def test_encoded_file_is_invisible_and_one_bit_less_is_visible(real_mesh, tmp_path):
    mesh = real_mesh("bimba_2502.ply")
    out = tmp_path / "bimba.drc"
    res = jndmesh.encode_draco(mesh, out)  # the default scene's light, unseen faces ignored
    assert out.is_file() and out.stat().st_size == res.size
    assert res.selection is not None and res.bits == res.selection.bits + res.bumped
    # Read the file back independently: order preserved, positions on the selected grid.
    decoded = DracoPy.decode(out.read_bytes())
    points = np.asarray(decoded.points, dtype=np.float64).reshape(-1, 3)
    np.testing.assert_array_equal(np.asarray(decoded.faces).reshape(-1, 3), np.asarray(mesh.faces))
    expected = jndmesh.quantize(mesh, res.bits)
    step = res.grid.step(res.bits)
    off = np.abs(points - expected) > 0.5 * step
    # Draco quantizes in single precision: a coordinate within float32 rounding of a half-step may go
    # to the other neighbour (one step away). Elsewhere the positions are ours to float32 precision.
    assert off.mean() < 0.005
    np.testing.assert_allclose(np.abs(points - expected)[off], step, rtol=1e-3)
    frac = ((np.asarray(mesh.vertices) - res.grid.origin) / step) % 1.0
    assert np.all(np.abs(frac[off] - 0.5) < 0.01)
    np.testing.assert_allclose(points[~off], expected[~off], rtol=0, atol=2e-6 * res.grid.side)
    assert jndmesh.visibility(mesh, points, unseen_faces="ignore", probabilities=False).score <= 1.0
    assert res.score <= 1.0
    # One bit less, through Draco too, is visible.
    _, fewer = jndmesh.draco_roundtrip(mesh, res.bits - 1, res.grid)
    assert jndmesh.visibility(mesh, fewer, unseen_faces="ignore", probabilities=False).score > 1.0
    assert res.gltfpack_vp == res.bits and res.bits_per_vertex > 0
    assert not [p for p in tmp_path.iterdir() if p.name != "bimba.drc"]  # no temporary left behind


def test_given_level_and_scene_wide_grid(real_mesh, tmp_path):
    mesh = real_mesh("lion_vase_2502.ply")
    grid = jndmesh.QuantizationGrid(origin=np.asarray(mesh.vertices).min(axis=0) - 0.5, side=2 * mesh.diagonal)
    res = jndmesh.encode_draco(mesh, tmp_path / "lion.drc", bits=12, grid=grid, lights=None)
    assert res.selection is None and res.bits == 12
    expected = grid.quantize(mesh.vertices, 12)
    near = np.abs(res.decoded - expected) < 2e-6 * grid.side
    assert near.mean() > 0.995  # the rest: half-step ties rounded the other way in single precision


def test_failure_leaves_no_file(real_mesh, tmp_path):
    mesh = real_mesh("bimba_2502.ply")
    out = tmp_path / "never.drc"
    with pytest.raises(jndmesh.Error, match="no quantization level"):
        jndmesh.encode_draco(mesh, out, levels=range(2, 5))
    assert not out.exists() and not list(tmp_path.iterdir())
