"""Automatic vertex quantization level (paper §5.2, MODEL_NOTES §9): the grid, the search against a full
scan, and the behaviour the paper reports (resolution, viewing distance, light energy)."""

from __future__ import annotations

import numpy as np
import pytest

import jndmesh
from jndmesh import quantization
from jndmesh.quantization import DEFAULT_SETTINGS, level_visibility


@pytest.fixture(scope="module")
def bimba(real_mesh):
    return real_mesh("bimba_2502.ply")


def test_grid_is_the_bounding_cube_and_rounds_to_the_nearest_point(bimba):
    V = np.asarray(bimba.vertices)
    grid = jndmesh.quantization_grid(bimba)
    np.testing.assert_array_equal(grid.origin, V.min(axis=0))
    assert grid.side == pytest.approx((V.max(axis=0) - V.min(axis=0)).max(), rel=1e-15)
    for bits in (6, 11, 16):
        step = grid.step(bits)
        assert step == pytest.approx(grid.side / (2**bits - 1), rel=1e-15)
        Q = jndmesh.quantize(bimba, bits)
        k = (Q - grid.origin) / step
        np.testing.assert_allclose(k, np.round(k), atol=1e-6)  # on the grid
        assert np.abs(Q - V).max() <= 0.5 * step * (1 + 1e-9)  # the nearest grid point per coordinate
        assert k.min() > -1e-6 and k.max() < 2**bits - 1 + 1e-6
    # Halves round up (Draco's and meshoptimizer's floor(x + 0.5)).
    g = jndmesh.QuantizationGrid(origin=(0, 0, 0), side=3.0)
    np.testing.assert_array_equal(g.quantize(np.array([[0.5, 1.5, 2.5]]), 2), [[1.0, 2.0, 3.0]])
    # Vertices that already sit on the grid do not move.
    np.testing.assert_array_equal(g.quantize(np.array([[1.0, 2.0, 3.0]]), 2), [[1.0, 2.0, 3.0]])


def test_search_finds_what_a_full_scan_finds_with_few_evaluations(bimba):
    # The scene's own light keeps the full scan cheap; S must fall level by level.
    grid = jndmesh.quantization_grid(bimba)
    scan = {b: level_visibility([bimba], grid, b, None, DEFAULT_SETTINGS, 2.0)[0] for b in range(3, 21)}
    values = [scan[b] for b in range(3, 21)]
    assert all(a > b for a, b in zip(values, values[1:]))
    expected = min(b for b, s in scan.items() if s <= 1.0)
    result = jndmesh.select_quantization(bimba, lights=None, bits=range(3, 21))
    assert result.bits == expected
    assert len(result.scores) <= 5  # 18 levels, from the middle (a mesh this small is not sampled)
    for b, s in result.scores.items():
        assert s == pytest.approx(scan[b], rel=1e-12)
    assert result.score <= 1.0 and scan[expected - 1] > 1.0
    assert result.step == pytest.approx(grid.step(expected))
    assert result.gltfpack_vp == expected
    # ϑ at the optimum, pooled, is the optimum's score.
    assert jndmesh.minkowski_score(result.theta[0]) == pytest.approx(result.score, rel=1e-12)
    # Restricting the range: the lowest level tried is the answer when it is already invisible; None
    # when even the finest one is visible.
    assert jndmesh.select_quantization(bimba, lights=None, bits=range(expected + 2, 21)).bits == expected + 2
    none = jndmesh.select_quantization(bimba, lights=None, bits=range(2, expected))
    assert none.bits is None and none.score is None and none.gltfpack_vp is None


def test_sampled_first_guess_leaves_the_answer_and_saves_profiles(real_mesh):
    # bimba_8857 is large enough for the search to start from a sample of its vertices (2000 of 8857):
    # the answer and the scores are still the full scan's. Passes over the mesh: the sample, the
    # predicted level with the one below it (one jnd_many pass), then single levels if the prediction missed.
    mesh = real_mesh("bimba_8857.ply")
    grid = jndmesh.quantization_grid(mesh)
    scan = {b: level_visibility([mesh], grid, b, None, DEFAULT_SETTINGS, 2.0)[0] for b in range(6, 21)}
    expected = min(b for b, s in scan.items() if s <= 1.0)
    calls = []
    original = quantization.levels_visibility

    def counting(meshes, grid_, bits, *args, **kw):
        calls.append((list(bits), kw.get("sample", args[4] if len(args) > 4 else None) is not None))
        return original(meshes, grid_, bits, *args, **kw)

    quantization.levels_visibility = counting
    try:
        result = jndmesh.select_quantization(mesh, lights=None)
    finally:
        quantization.levels_visibility = original
    assert result.bits == expected
    assert calls[0] == ([13], True)  # the sample, at the middle level
    assert not any(sampled for _, sampled in calls[1:])
    assert len(calls[1]) and len(calls[1][0]) == 2 and calls[1][0][1] == calls[1][0][0] + 1  # a level and the one above
    assert len(calls) <= 3
    assert expected in result.scores and expected - 1 in result.scores
    for b, s in result.scores.items():
        assert s == pytest.approx(scan[b], rel=1e-12)
    # The sample's ϑ: the full profile's at the sampled vertices; several levels at once: each its own.
    idx = quantization._even_sample(mesh.n_vertices)
    assert len(idx) == 2000 and idx[0] == 0 and idx[-1] == mesh.n_vertices - 1
    _, theta = level_visibility([mesh], grid, 13, None, DEFAULT_SETTINGS, 2.0, sample=[idx])
    full = level_visibility([mesh], grid, 13, None, DEFAULT_SETTINGS, 2.0)[1][0]
    np.testing.assert_array_equal(theta[0], full[idx])
    band4 = DEFAULT_SETTINGS.replace(lights=jndmesh.GrazingBandLights(n=4))
    both = quantization.levels_visibility([mesh], grid, [12, 13], jndmesh.Scene(), band4, 2.0)
    for b, (score, th) in zip([12, 13], both):
        alone = level_visibility([mesh], grid, b, jndmesh.Scene(), band4, 2.0)
        assert score == alone[0]
        np.testing.assert_array_equal(th[0], alone[1][0])


def test_light_independent_level_and_what_moves_it(bimba, real_mesh):
    igl = pytest.importorskip("igl")
    band = jndmesh.GrazingBandLights()
    base = jndmesh.select_quantization(bimba, lights=band)  # light-independent (64 band lights), default scene
    assert base.bits is not None and base.score <= 1.0
    assert base.scores[base.bits - 1] > 1.0 if base.bits - 1 in base.scores else True
    assert len(base.scores) <= 4
    # Higher resolution (1-to-4 midpoint subdivision of the same surface) needs more bits.
    V, F = igl.upsample(np.asarray(bimba.vertices, dtype=np.float64), np.asarray(bimba.faces, dtype=np.int64))
    finer = jndmesh.select_quantization(jndmesh.Mesh(V, F), lights=band)
    assert finer.bits > base.bits
    # A farther observer (4x the viewing distance) and a weaker light (a quarter of the energy) lower S at
    # every level (on this coarse mesh by less than a bit: 0.77 -> 0.73 at 7 bits; feline_49864 loses a
    # bit or two, docs/validation.md).
    scene = jndmesh.Scene()
    far = jndmesh.Scene(viewer=jndmesh.Viewer(distance_cm=4 * scene.viewer.distance_cm))
    dim = jndmesh.Scene(light=jndmesh.DirectionalLight(energy=0.25))
    grid = jndmesh.quantization_grid(bimba)
    for other in (far, dim):
        assert jndmesh.select_quantization(bimba, other, lights=band).bits <= base.bits
        for b in (base.bits - 1, base.bits):
            s_other = level_visibility([bimba], grid, b, other, DEFAULT_SETTINGS.replace(lights=band), 2.0)[0]
            assert s_other < level_visibility([bimba], grid, b, None, DEFAULT_SETTINGS.replace(lights=band), 2.0)[0]


def test_meshes_can_share_one_grid(real_mesh):
    a = real_mesh("bimba_2502.ply")
    lion = real_mesh("lion_vase_2502.ply")
    b = jndmesh.Mesh(np.asarray(lion.vertices) + np.array([3.0, 0.0, 0.0]), lion.faces)
    both = jndmesh.select_quantization([a, b], lights=None)
    grid = jndmesh.quantization_grid([a, b])
    all_v = np.concatenate([a.vertices, b.vertices])
    np.testing.assert_array_equal(grid.origin, all_v.min(axis=0))
    assert np.array_equal(both.grid.origin, grid.origin) and both.grid.side == grid.side
    # The pooled score is the Minkowski mean over every vertex of both meshes.
    sa, ta = level_visibility([a], grid, both.bits, None, DEFAULT_SETTINGS, 2.0)
    sb, tb = level_visibility([b], grid, both.bits, None, DEFAULT_SETTINGS, 2.0)
    pooled = np.sqrt((a.n_vertices * sa**2 + b.n_vertices * sb**2) / (a.n_vertices + b.n_vertices))
    assert both.score == pytest.approx(pooled, rel=1e-12)
    assert [len(t) for t in both.theta] == [a.n_vertices, b.n_vertices]
    # A coarser shared grid (larger cube) needs at least as many bits as the mesh alone.
    assert both.bits >= jndmesh.select_quantization(a, lights=None).bits


def test_bad_input_raises(bimba):
    for bits in ([], [0], [31], [6.5], [True]):
        with pytest.raises(jndmesh.InputError, match="bits"):
            jndmesh.select_quantization(bimba, bits=bits, lights=None)
    with pytest.raises(jndmesh.InputError, match="side"):
        jndmesh.QuantizationGrid(origin=(0, 0, 0), side=0.0)
    with pytest.raises(jndmesh.InputError, match="origin"):
        jndmesh.QuantizationGrid(origin=(0, np.nan, 0), side=1.0)
    with pytest.raises(jndmesh.InputError, match="outside"):
        jndmesh.QuantizationGrid(origin=(0, 0, 0), side=1e-3).quantize(bimba.vertices, 8)
    with pytest.raises(jndmesh.InputError, match="Mesh"):
        jndmesh.select_quantization([], lights=None)


def test_pair_of_levels_keeps_the_bracket_when_s_is_not_monotone(real_mesh, monkeypatch):
    # Synthetic scores: the sample predicts 12; S(11) <= 1 < S(12) (not monotone). The search must go on
    # below 11 (to a level with S > 1) instead of stopping at a crossed bracket.
    mesh = real_mesh("bimba_8857.ply")
    S = {b: 2.0 ** (12 - b) * 1.5 for b in range(6, 21)}
    S[11], S[12] = 0.9, 1.1
    seen = []

    def fake(meshes, grid, bits, *args, **kw):
        sample = kw.get("sample", args[4] if len(args) > 4 else None)
        seen.append(list(bits))
        if sample is not None:
            return [(0.9 * ((1 << 12) - 1) / ((1 << 13) - 1), [np.zeros(1)])]  # predicts 12 from level 13
        return [(S[b], [np.zeros(mesh.n_vertices)]) for b in bits]

    monkeypatch.setattr(quantization, "levels_visibility", fake)
    result = jndmesh.select_quantization(mesh, lights=None)
    assert seen[1] == [11, 12]
    assert result.bits == 11 and 10 in result.scores and result.scores[10] > 1.0
