"""Automatic vertex quantization level (paper §5.2, MODEL_NOTES §9).

The grid is the one Draco and glTF quantizers use: the bounding cube of the vertices (``side`` = the
largest extent, ``origin`` = the minimum corner), ``step = side / (2^b - 1)``, and
``v' = origin + round((v - origin) / step) * step`` with halves rounded up (``floor(x + 0.5)``, as
Draco and meshoptimizer do; the offsets are non-negative). The optimal level is the lowest ``b`` with
visibility score S <= 1 (Eq. 19), ϑ being each vertex's displacement over its JND along that
displacement. By default the JND is the scene's: its light, and only the faces its camera sees (the paper's
Figs. 10-12 are renderings from one viewpoint; docs/model.md, "Agreement with the paper", measures why).
For unknown lighting, ``lights=GrazingBandLights()`` gives the light-independent JND, which depends on no
light direction; it is not the more cautious choice: on the paper's meshes it asks for about two bits fewer
than the scene's front light, whose score is decided at the silhouette's terminator, which the band keeps
out of every two-ring (docs/validation.md, docs/model.md).

S falls as bits grow (the step halves with every bit), so the levels are searched, not scanned: each
evaluation predicts the answer from S proportional to the step, the next level tried is that
prediction (or the middle of the bracket when a prediction missed), and the search stops when the
lowest level with S <= 1 sits right above a level with S > 1 (or at an end of the range). The first
prediction comes from the JND of an evenly spaced sample of the vertices (one in twenty, at least
2000) at the middle level, about a twentieth of a profile, and that level and the one below it are
evaluated together in one pass (``jnd_many``: each vertex's light set, initial contrasts, regularities
and frequencies serve both levels). When the prediction holds, that is the whole search: 2 JND profiles
at the cost of about 1.6 instead of 15. Only the full profiles' S are scores. What does not depend on the level (the grid, the scene, the light set)
is computed once; each level needs its own JND profile because every vertex moves along a new
direction, but not its own light sets, contrasts and regularities.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Union

import numpy as np

from . import _core
from .meshlike import MeshLike, as_mesh, is_mesh_like
from .orientation import warn_if_inward
from .jnd import jnd_many
from .scene import SceneLike
from .settings import JndSettings, resolve
from ._checks import integer, real
from .visibility import check_minkowski_exponent, minkowski_score

MeshOrMeshes = Union[MeshLike, Sequence[MeshLike]]
#: gltfpack's ``-vp`` accepts 1..16 bits.
GLTFPACK_MAX_BITS = 16


@dataclass(frozen=True)
class QuantizationGrid:
    """A uniform grid over a cube: ``origin`` (3,) and ``side``, in scene units."""

    origin: np.ndarray
    side: float

    def __post_init__(self):
        origin = np.asarray(self.origin, dtype=np.float64).reshape(-1)
        if origin.shape != (3,) or not np.all(np.isfinite(origin)):
            raise _core.InputError(f"grid origin must be 3 finite numbers, got {self.origin!r}")
        side = real("grid side", self.side, 0.0, None, lo_open=True)
        if not side >= 1e-150 * max(1.0, float(np.abs(origin).max())):
            raise _core.InputError(f"grid side {side!r} is too small for its origin {origin.tolist()} (steps would round to 0)")
        object.__setattr__(self, "origin", origin)
        object.__setattr__(self, "side", side)

    def step(self, bits: int) -> float:
        """Grid spacing at ``bits`` per coordinate: side / (2^bits - 1)."""
        return self.side / float((1 << _check_bits(bits)) - 1)

    def quantize(self, vertices: np.ndarray, bits: int) -> np.ndarray:
        """The grid point nearest each vertex (halves rounded up)."""
        V = np.asarray(vertices, dtype=np.float64)
        step = self.step(bits)
        q = np.floor((V - self.origin) / step + 0.5)
        if np.any(q < 0) or np.any(q > (1 << bits) - 1):
            raise _core.InputError("vertices lie outside the quantization grid's cube")
        return self.origin + q * step


def _check_bits(bits) -> int:
    return integer("bits", bits, 1, 30)


def _as_list(meshes: MeshOrMeshes) -> List[_core.Mesh]:
    if is_mesh_like(meshes):
        return [as_mesh(meshes)]
    try:
        out = [as_mesh(m) for m in meshes]
    except TypeError:  # not iterable
        out = []
    if not out:
        raise _core.InputError(f"expected a mesh (jndmesh.Mesh, (vertices, faces), trimesh, ...) or a non-empty "
                               f"sequence of them, got {type(meshes).__name__}")
    return out


def quantization_grid(meshes: MeshOrMeshes) -> QuantizationGrid:
    """The bounding cube of every vertex of ``meshes`` (one mesh, or several sharing one grid as in a
    scene): origin = the minimum corner, side = the largest extent (1 if all vertices coincide)."""
    V = np.concatenate([np.asarray(m.vertices) for m in _as_list(meshes)])
    lo, hi = V.min(axis=0), V.max(axis=0)
    side = float((hi - lo).max())
    return QuantizationGrid(origin=lo, side=side if side > 0 else 1.0)


def quantize(mesh: MeshLike, bits: int, grid: Optional[QuantizationGrid] = None) -> np.ndarray:
    """The vertices of ``mesh`` quantized at ``bits`` per coordinate on ``grid`` (default: its own cube)."""
    mesh = as_mesh(mesh)
    return (grid or quantization_grid(mesh)).quantize(mesh.vertices, bits)


@dataclass(frozen=True)
class QuantizationResult:
    """``bits``: the optimal level (None when even the finest level tried is visible); ``scores``: S of
    every level evaluated, in evaluation order; ``theta``: per-vertex ϑ at the optimum (one array per
    mesh); ``grid``, and ``step`` at the optimum; ``gltfpack_vp``: the equivalent gltfpack/meshoptimizer
    ``-vp`` value (the same grid; None above 16 bits, which -vp does not offer)."""

    bits: Optional[int]
    scores: Dict[int, float]
    theta: List[np.ndarray]
    grid: QuantizationGrid
    levels: List[int] = field(default_factory=list)

    @property
    def step(self) -> Optional[float]:
        return None if self.bits is None else self.grid.step(self.bits)

    @property
    def gltfpack_vp(self) -> Optional[int]:
        return self.bits if self.bits is not None and self.bits <= GLTFPACK_MAX_BITS else None

    @property
    def score(self) -> Optional[float]:
        """S at the optimum."""
        return None if self.bits is None else self.scores[self.bits]


#: The levels tried by default, bits per coordinate (the paper's Fig. 10 axis and beyond).
DEFAULT_BITS = range(6, 21)

#: The JND settings of the quantization search: JndSettings' defaults, except that the faces the scene's
#: camera does not see are ignored (the paper's Figs. 10-12 are fixed views; docs/model.md, "Agreement
#: with the paper"). Pass ``settings=`` (or ``unseen_faces="count"``) for an interactive viewer.
DEFAULT_SETTINGS = JndSettings(unseen_faces="ignore")


def level_visibility(meshes: List[_core.Mesh], grid: QuantizationGrid, bits: int, scene, settings: JndSettings,
                     p: float = 2.0, progress=None, sample: Optional[List[np.ndarray]] = None):
    """S (pooled over all vertices of all meshes) and per-mesh ϑ at one level; with ``sample`` (vertex
    indices per mesh), S and ϑ of those vertices only."""
    return levels_visibility(meshes, grid, [bits], scene, settings, p, progress, sample)[0]


def displacement_directions(mesh: _core.Mesh, d: np.ndarray):
    """Each vertex's unit direction of displacement ``d`` (N, 3) for its JND (the normal for a vertex that
    does not move), with the magnitudes and which vertices move."""
    mag = np.linalg.norm(d, axis=1)
    moved = mag > 0
    u = np.where(moved[:, None], d / np.where(moved, mag, 1.0)[:, None], np.asarray(mesh.vertex_normals))
    u[~u.any(axis=1)] = (0.0, 0.0, 1.0)  # an unmoved, unreferenced vertex: its threshold is unused
    return u, mag, moved


def levels_visibility(meshes: List[_core.Mesh], grid: QuantizationGrid, bits: Sequence[int], scene,
                      settings: JndSettings, p: float = 2.0, progress=None, sample: Optional[List[np.ndarray]] = None):
    """``level_visibility`` of several levels, [(S, per-mesh ϑ)] in the order of ``bits``: their JND
    profiles come from one pass over each mesh (``jnd_many``), which shares each vertex's
    direction-independent state between the levels."""
    thetas: List[List[np.ndarray]] = [[] for _ in bits]
    for k, mesh in enumerate(meshes):
        V = np.asarray(mesh.vertices, dtype=np.float64)
        idx = None if sample is None else sample[k]
        fields, moves = [], []
        for b in bits:
            u, mag, moved = displacement_directions(mesh, grid.quantize(V, b) - V)
            fields.append(u)
            moves.append((mag, moved) if idx is None else (mag[idx], moved[idx]))
        results = jnd_many(mesh, scene, directions=fields, settings=settings, progress=progress, vertices=idx)
        for level, (r, (mag, moved)) in enumerate(zip(results, moves)):
            t = np.array(r.threshold)
            thetas[level].append(np.where(moved, mag / t, 0.0))
    return [(minkowski_score(np.concatenate(th), p), th) for th in thetas]


def _even_sample(n: int, fraction: float = 0.05, least: int = 2000) -> np.ndarray:
    """Evenly spaced vertex indices: a ``fraction`` of ``n`` but at least ``least`` (all if fewer)."""
    m = min(n, max(least, int(math.ceil(fraction * n))))
    return np.unique(np.linspace(0, n - 1, m).round().astype(np.int64)) if n else np.zeros(0, dtype=np.int64)


def select_quantization(
    mesh: MeshOrMeshes,
    scene: SceneLike = None,
    bits: Sequence[int] = DEFAULT_BITS,
    settings: Optional[JndSettings] = None,
    p: float = 2.0,
    grid: Optional[QuantizationGrid] = None,
    progress=None,
    **conveniences,
) -> QuantizationResult:
    """The lowest quantization level in ``bits`` whose distortion is invisible (S <= 1).

    ``mesh``: one mesh or several sharing one grid (their bounding cube, or ``grid``), pooled into one
    score. ``settings``: the JND's (default ``DEFAULT_SETTINGS``: the scene's own light, the faces the
    camera does not see ignored), or its fields as keywords: ``lights=GrazingBandLights()`` for the
    light-independent JND, for unknown lighting (see the module docstring: not the more cautious
    choice); ``unseen_faces="count"`` for an interactive viewer. See the module docstring for the search."""
    settings = resolve(settings, DEFAULT_SETTINGS, **conveniences)
    meshes = _as_list(mesh)
    p = check_minkowski_exponent(p)
    for m in meshes:
        warn_if_inward(m, "select_quantization", settings)
    if isinstance(bits, (str, bytes)) or not hasattr(bits, "__iter__"):
        raise _core.InputError(f"bits must be a sequence of levels in [1, 30], got {bits!r}")
    levels = sorted({_check_bits(b) for b in bits})
    if not levels:
        raise _core.InputError("bits must name at least one level")
    if grid is not None and not isinstance(grid, QuantizationGrid):
        raise _core.InputError(f"grid must be a jndmesh.QuantizationGrid, got {type(grid).__name__}")
    grid = grid or quantization_grid(meshes)
    scores: Dict[int, float] = {}
    thetas: Dict[int, List[np.ndarray]] = {}

    def evaluate(*indices: int) -> List[float]:
        bs = [levels[i] for i in indices]
        for b, (score, theta) in zip(bs, levels_visibility(meshes, grid, bs, scene, settings, p, progress)):
            scores[b], thetas[b] = score, theta
        return [scores[b] for b in bs]

    def predicted(i_last: int) -> int:
        """The lowest level that S proportional to the step predicts invisible, from level i_last."""
        b_last, s_last = levels[i_last], scores[levels[i_last]]
        for b in levels:
            if s_last * ((1 << b_last) - 1) / ((1 << b) - 1) <= 1.0:
                return b
        return levels[-1] + 1

    lo, hi = -1, len(levels)  # levels[lo] visible (S > 1), levels[hi] invisible (S <= 1); sentinels outside
    last, bisect = None, True
    # The first level: predicted from a sample of the vertices at the middle level (when the sample is
    # much smaller than the meshes; a wrong prediction costs evaluations, never a wrong answer).
    middle = len(levels) // 2
    sample = [_even_sample(m.n_vertices) for m in meshes]
    first: Optional[int] = None
    if len(levels) > 2 and sum(map(len, sample)) * 4 < sum(m.n_vertices for m in meshes):
        s_sample, _ = level_visibility(meshes, grid, levels[middle], scene, settings, p, progress, sample)
        b0 = levels[middle]
        first = next((b for b in levels if s_sample * ((1 << b0) - 1) / ((1 << b) - 1) <= 1.0), levels[-1] + 1)
    if first is not None and hi - lo > 1:
        # The predicted level and the one below it, in one pass (they share each vertex's
        # direction-independent state): when the prediction holds, that is the whole search.
        i = min(max(int(np.searchsorted(levels, first)), lo + 1), hi - 1)
        pair = [i - 1, i] if i - 1 > lo else [i]
        for j, score in zip(pair, evaluate(*pair)):  # ascending: a visible level above an invisible one is ignored
            if score <= 1.0:
                hi = min(hi, j)
            elif j < hi:
                lo = max(lo, j)
        last, bisect = (hi if hi in pair else lo), False
    while hi - lo > 1:
        if bisect:
            i, want = (lo + hi) // 2, None
        else:
            want = predicted(last)
            i = min(max(int(np.searchsorted(levels, want)), lo + 1), hi - 1)
        invisible = evaluate(i)[0] <= 1.0
        if invisible:
            hi = i
        else:
            lo = i
        # After a prediction the outcome contradicted (a level predicted invisible was visible, or the
        # reverse), bisect once: a poor model (S far from proportional to the step) costs bisection steps,
        # not a scan.
        bisect = want is not None and invisible != (levels[i] >= want)
        last = i
    best = levels[hi] if hi < len(levels) else None
    theta = thetas[best] if best is not None else []
    return QuantizationResult(bits=best, scores=scores, theta=theta, grid=grid, levels=levels)
