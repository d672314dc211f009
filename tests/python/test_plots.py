"""The matplotlib plots: they draw the model's own curves and write PNG files atomically."""

from __future__ import annotations

import numpy as np
import pytest

import jndmesh

pytest.importorskip("matplotlib")


def test_csf_and_masking_plots_draw_the_model(tmp_path):
    fig = jndmesh.plots.plot_csf(luminances=(10, 300), path=tmp_path / "csf.png")
    line = fig.axes[0].lines[1]
    f, s = line.get_data()
    np.testing.assert_allclose(s, jndmesh.csf(f, np.full_like(f, 300.0)), rtol=1e-12)
    fig = jndmesh.plots.plot_masking(regularities=(0.0, 0.1), path=tmp_path / "mask.png")
    c, d = fig.axes[0].lines[0].get_data()
    np.testing.assert_allclose(d, jndmesh.discrimination(c, np.zeros_like(c)), rtol=1e-12)
    assert (tmp_path / "csf.png").stat().st_size > 1000 and (tmp_path / "mask.png").is_file()


def test_quantization_and_histogram_plots(tmp_path, sample_mesh):
    q = jndmesh.select_quantization(sample_mesh, lights=None)
    fig = jndmesh.plots.plot_quantization(q, path=tmp_path / "q.png")
    bits, scores = fig.axes[0].lines[0].get_data()
    assert list(bits) == sorted(q.scores) and q.bits in bits
    t = jndmesh.jnd(sample_mesh).threshold
    jndmesh.plots.plot_jnd_histogram(t, sample_mesh.diagonal, path=tmp_path / "h.png")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["h.png", "q.png"]
