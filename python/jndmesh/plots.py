"""Plots of the model and of the applications with matplotlib (headless, Agg): the CSF surface (paper
Fig. 5), the masking curves (Fig. 8), the score-versus-bits curve of a quantization with the chosen level
(Fig. 10) and JND histograms. Each function returns the matplotlib Figure and, given ``path``, writes a PNG
atomically."""

from __future__ import annotations

import os
from typing import Optional, Sequence, Union

import numpy as np

from ._files import atomic_write
from .extras import require
from .scene import SceneLike
from .model import csf, discrimination


def _figure():
    require("pictures", "plots")
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    return Figure(figsize=(6.4, 4.4), dpi=100, layout="constrained")


def _save(fig, path: Optional[Union[str, os.PathLike]]):
    if path is not None:
        atomic_write(path, lambda tmp: fig.savefig(tmp, format="png"))
    return fig


def plot_csf(scene: SceneLike = None, luminances: Sequence[float] = (1, 10, 100, 300, 1000), path=None):
    """csf(f, l) against frequency (log axes) for several global luminances, and the CSF surface over
    frequency and luminance (Eq. 9, Fig. 5)."""
    fig = _figure()
    fig.set_size_inches(11.0, 4.4)
    ax, sf = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    f = np.logspace(np.log10(0.5), np.log10(30), 200)
    for l in luminances:
        ax.plot(f, csf(f, np.full_like(f, float(l)), scene), label=f"{l:g} cd/m²")
    ax.set(xscale="log", yscale="log", xlabel="spatial frequency (cpd)", ylabel="sensitivity", title="Contrast sensitivity (Eq. 9)")
    ax.legend()
    fg, lg = np.meshgrid(np.logspace(np.log10(0.5), np.log10(30), 120), np.logspace(-1, 3, 100))
    S = csf(fg.ravel(), lg.ravel(), scene).reshape(fg.shape)
    mesh = sf.pcolormesh(fg, lg, np.log10(np.maximum(S, 1e-3)), shading="auto", cmap="viridis")
    sf.contour(fg, lg, np.log10(np.maximum(S, 1e-3)), levels=[0, 1, 2], colors="white", linewidths=0.8)
    sf.set(xscale="log", yscale="log", xlabel="spatial frequency (cpd)", ylabel="global luminance (cd/m²)",
           title="log10 csf(f, l)")
    fig.colorbar(mesh, ax=sf)
    return _save(fig, path)


def plot_masking(scene: SceneLike = None, regularities: Sequence[float] = (0.0, 1e-4, 1e-3, 1e-2, 1e-1), path=None):
    """The discrimination threshold dis(c, r) against the normalized contrast for several regularities
    (Eq. 13, Fig. 8)."""
    fig = _figure()
    ax = fig.add_subplot()
    c = np.logspace(-2, 2, 200)
    for r in regularities:
        ax.plot(c, discrimination(c, np.full_like(c, float(r)), scene), label=f"r = {r:g}")
    ax.set(xscale="log", yscale="log", xlabel="normalized contrast c · csf", ylabel="threshold elevation",
           title="Contrast masking (Eq. 13)")
    ax.legend()
    return _save(fig, path)


def plot_quantization(result, path=None, title: str = ""):
    """S against bits per coordinate for the levels a `select_quantization` evaluated, the S = 1 line and
    the chosen level (Fig. 10)."""
    fig = _figure()
    ax = fig.add_subplot()
    bits = sorted(result.scores)
    ax.semilogy(bits, [result.scores[b] for b in bits], "o-", label="S at each level tried")
    ax.axhline(1.0, color="grey", ls="--", lw=1, label="S = 1 (visible above)")
    ax.set_xticks(range(min(bits), max(bits) + 1) if bits else [])  # every level, integer ticks
    if result.bits is not None:
        ax.semilogy([result.bits], [result.scores[result.bits]], "o", ms=12, mfc="none", color="C3",
                    label=f"optimal: {result.bits} bits")
    ax.set(xlabel="bits per coordinate", ylabel="visibility score S", title=title or "Quantization level (§5.2)")
    ax.legend()
    return _save(fig, path)


def plot_jnd_histogram(thresholds: np.ndarray, diagonal: float = 1.0, path=None, title: str = ""):
    """Histogram of JND thresholds relative to ``diagonal`` (log bins)."""
    fig = _figure()
    ax = fig.add_subplot()
    t = np.asarray(thresholds, dtype=np.float64) / diagonal
    t = t[np.isfinite(t) & (t > 0)]
    ax.hist(t, bins=np.logspace(np.log10(t.min()), np.log10(t.max()), 60) if t.size else 10)
    ax.set(xscale="log", xlabel="JND / bounding-box diagonal", ylabel="vertices", title=title or "JND profile")
    return _save(fig, path)
