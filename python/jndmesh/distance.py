"""Geometric distances between two surfaces (MODEL_NOTES §9): the MRMS of [CRS98] (the larger of the two
one-sided RMS surface distances) and the Hausdorff distance, from dense area-weighted surface samples.

Closest points come from libigl (``igl.point_mesh_squared_distance``, an AABB tree), so both surfaces
may have any connectivity. Sampling is seeded: the same inputs give the same numbers.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Tuple, Union

import numpy as np

from . import _core
from .extras import require
from ._checks import integer
from ._checks import seed as checked_seed

SurfaceLike = Union[_core.Mesh, Tuple[np.ndarray, np.ndarray]]

#: Default sample count: this many per face, and at least DEFAULT_MIN_SAMPLES in all.
DEFAULT_SAMPLES_PER_FACE = 10
DEFAULT_MIN_SAMPLES = 100_000


def _arrays(surface: SurfaceLike, what: str) -> Tuple[np.ndarray, np.ndarray]:
    if isinstance(surface, _core.Mesh):
        return np.asarray(surface.vertices, dtype=np.float64), np.asarray(surface.faces, dtype=np.int64)
    try:
        V, F = surface
    except (TypeError, ValueError):
        raise _core.InputError(f"{what} must be a jndmesh.Mesh or a (vertices, faces) pair") from None
    # Building a Mesh validates shapes, indices and finiteness with the library's own messages.
    mesh = _core.Mesh(V, F)
    return np.asarray(mesh.vertices, dtype=np.float64), np.asarray(mesh.faces, dtype=np.int64)


def sample_surface(vertices: np.ndarray, faces: np.ndarray, n: int, seed: int = 0) -> np.ndarray:
    """n points drawn uniformly over the surface (faces chosen by area, uniform barycentrics by the
    square-root rule), from a seeded generator. Zero-area faces are never chosen."""
    n = integer("n (samples)", n, 1, 10**10)
    seed = checked_seed(seed)
    V = np.asarray(vertices, dtype=np.float64)
    F = np.asarray(faces)
    if V.ndim != 2 or V.shape[1] != 3 or not np.all(np.isfinite(V)):
        raise _core.InputError(f"vertices must be a finite (N, 3) array, got shape {V.shape}")
    if F.ndim != 2 or F.shape[1] != 3 or (F.size and F.dtype.kind not in "iu"):
        raise _core.InputError(f"faces must be an (M, 3) integer array, got shape {F.shape} dtype {F.dtype}")
    F = F.astype(np.int64)
    if F.size and (F.min() < 0 or F.max() >= len(V)):  # numpy's IndexError before
        bad = int(np.flatnonzero((F < 0).any(axis=1) | (F >= len(V)).any(axis=1))[0])
        raise _core.InputIndexError(f"face {bad} refers to vertex {F[bad].tolist()}, but there are {len(V)} vertices")
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    total = area.sum()
    if not total > 0:
        raise _core.InputError("cannot sample a surface of zero area")
    # Points, their faces, three weights and libigl's closest points and distances: ~120 bytes each.
    _core.require_memory(120 * int(n), f"sampling {int(n):,} surface points")
    rng = np.random.default_rng(seed)
    face = rng.choice(len(F), size=n, p=area / total)
    r1, r2 = rng.random(n), rng.random(n)
    s = np.sqrt(r1)
    w0, w1, w2 = 1.0 - s, s * (1.0 - r2), s * r2
    return w0[:, None] * a[face] + w1[:, None] * b[face] + w2[:, None] * c[face]


@dataclass(frozen=True)
class SurfaceDistance:
    """One-sided distances from samples of A to B (``*_ab``) and of B to A (``*_ba``), in scene units."""

    rms_ab: float
    rms_ba: float
    max_ab: float
    max_ba: float
    samples: int

    @property
    def mrms(self) -> float:
        """The larger one-sided RMS distance ([CRS98], the paper's MRMS)."""
        return max(self.rms_ab, self.rms_ba)

    @property
    def hausdorff(self) -> float:
        """The larger one-sided maximum distance (sampled: a lower bound of the exact Hausdorff distance)."""
        return max(self.max_ab, self.max_ba)


def _one_sided(points: np.ndarray, V: np.ndarray, F: np.ndarray) -> Tuple[float, float]:
    import igl

    d2, _, _ = igl.point_mesh_squared_distance(points, V, F)
    d2 = np.maximum(np.asarray(d2, dtype=np.float64), 0.0)
    return float(np.sqrt(d2.mean())), float(np.sqrt(d2.max()))


def surface_distance(a: SurfaceLike, b: SurfaceLike, samples: Optional[int] = None, seed: int = 0) -> SurfaceDistance:
    """Both one-sided RMS and maximum distances between surfaces ``a`` and ``b``: ``samples`` points on
    each (default: 10 per face of the larger mesh, at least 100 000), plus every vertex for the maxima."""
    require("geometry", "surface distances (mrms, hausdorff)")
    Va, Fa = _arrays(a, "a")
    Vb, Fb = _arrays(b, "b")
    n = (integer("samples", samples, 1, 10**10) if samples is not None
         else max(DEFAULT_MIN_SAMPLES, DEFAULT_SAMPLES_PER_FACE * max(len(Fa), len(Fb))))
    seed = checked_seed(seed)
    if seed == 2**63 - 1:
        raise _core.InputError("seed must be below 2**63 - 1 (the second surface uses seed + 1)")
    Pa = sample_surface(Va, Fa, n, seed)
    Pb = sample_surface(Vb, Fb, n, seed + 1)
    rms_ab, max_ab = _one_sided(Pa, Vb, Fb)
    rms_ba, max_ba = _one_sided(Pb, Va, Fa)
    # The maxima also look at the vertices (corners are where a sampled maximum is most often missed).
    used_a, used_b = np.unique(Fa), np.unique(Fb)
    max_ab = max(max_ab, _one_sided(Va[used_a], Vb, Fb)[1])
    max_ba = max(max_ba, _one_sided(Vb[used_b], Va, Fa)[1])
    return SurfaceDistance(rms_ab=rms_ab, rms_ba=rms_ba, max_ab=max_ab, max_ba=max_ba, samples=n)


def mrms(a: SurfaceLike, b: SurfaceLike, samples: Optional[int] = None, seed: int = 0) -> float:
    """MRMS [CRS98]: the larger of the two one-sided RMS surface distances between ``a`` and ``b`` (scene units)."""
    return surface_distance(a, b, samples, seed).mrms


def hausdorff(a: SurfaceLike, b: SurfaceLike, samples: Optional[int] = None, seed: int = 0) -> float:
    """Symmetric Hausdorff distance between ``a`` and ``b`` from surface samples and vertices (scene units)."""
    return surface_distance(a, b, samples, seed).hausdorff
