"""Noise injection and its calibration (paper §5.1, Eqs. 16-17, MODEL_NOTES §9).

``v'_i = v_i + rnd_i M(v_i) dir_i`` with ``rnd_i`` in {-1, +1} and ``M`` uniform (beta), roughness-modulated
(beta lr(v_i), the [WTM12] roughness computed in C++) or JND-modulated (beta jnd(v_i; rnd_i dir_i), the
threshold along the direction the vertex actually moves).

Calibration: ϑ_i = |v'_i - v_i| / jnd(v_i; direction of the move) is proportional to beta for a fixed
pattern of signs and directions, so the visibility score S (Eq. 19) is too: the beta at which S = 1 is
1 / S(beta = 1), exactly. ``calibrate_noise`` computes it that way from one JND profile shared by all
three modes, then (``verify=True``) injects the noise at that beta and measures S again with
``visibility`` (an independent path: directions taken from the displaced vertices).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, Iterable, Optional, Tuple, Union

import numpy as np

from . import _core
from .meshlike import MeshLike, as_mesh
from ._checks import real
from ._checks import seed as checked_seed
from .distance import surface_distance
from .jnd import jnd
from .scene import SceneLike
from .settings import JndSettings, resolve
from .orientation import inward_checked, warn_if_inward
from .visibility import minkowski_score, visibility

MODES = ("uniform", "roughness", "jnd")


def roughness(mesh: MeshLike, min_half_weight: Optional[float] = None, max_half_weight: Optional[float] = None) -> np.ndarray:
    """Per-vertex local roughness of [WTM12] (MODEL_NOTES §9): ``| |K_i| - sum_j w_ij |K_j| / sum_j w_ij |``
    with K the angle deficit and w the cotangent weights, each half cot/2 clamped to
    [min_half_weight, max_half_weight] (defaults from C++: 0.001, 1000). 0 for unreferenced vertices."""
    mesh = as_mesh(mesh)
    d = _core.roughness_defaults
    lo = d["min_half_weight"] if min_half_weight is None else real("min_half_weight", min_half_weight, 0.0, None)
    hi = d["max_half_weight"] if max_half_weight is None else real("max_half_weight", max_half_weight, 0.0, None)
    return _core.roughness(mesh, lo, hi)


def angle_deficit(mesh: MeshLike) -> np.ndarray:
    """Per-vertex angle deficit K_i: 2 pi minus the sum of its corner angles (pi minus it on the boundary)."""
    mesh = as_mesh(mesh)
    return _core.angle_deficit(mesh)


@dataclass(frozen=True)
class Noise:
    """Injected noise: ``vertices`` = v + sign * magnitude * direction (unit directions, before the sign).
    ``saturated`` ("jnd" mode; None otherwise): the vertices whose search saw no change up to the cap
    (``JndSettings.scan_end``, 0.1 D), moved by beta times the cap: spikes on folds and needles that the
    contrast model does not see (docs/model.md, "Agreement with the paper": Fig. 9)."""

    vertices: np.ndarray
    sign: np.ndarray
    direction: np.ndarray
    magnitude: np.ndarray
    mode: str
    beta: float
    seed: int
    saturated: Optional[np.ndarray] = None

    @property
    def displacement(self) -> np.ndarray:
        return (self.sign * self.magnitude)[:, None] * self.direction


def noise_pattern(mesh: MeshLike, direction: Union[str, np.ndarray] = "normal", seed: int = 0) -> Tuple[np.ndarray, np.ndarray]:
    """The random part of Eq. 16, from ``numpy.random.default_rng(seed)``: first the signs (N draws of
    {-1, +1}), then, for ``direction="random"``, N directions uniform on the sphere (normalized Gaussian
    triples). ``direction`` is "normal" (the vertex normals), "random" or an (N, 3) array (normalized
    here). Unreferenced vertices (zero normal) get a zero direction: they never move."""
    mesh = as_mesh(mesh)
    n = mesh.n_vertices
    rng = np.random.default_rng(checked_seed(seed))
    sign = (rng.integers(0, 2, size=n) * 2 - 1).astype(np.float64)
    if isinstance(direction, str):
        if direction == "normal":
            d = np.array(mesh.vertex_normals, dtype=np.float64)
        elif direction == "random":
            d = rng.standard_normal((n, 3))
            d /= np.linalg.norm(d, axis=1, keepdims=True)
        else:
            raise _core.InputError(f"direction must be 'normal', 'random' or an (N, 3) array, got {direction!r}")
    else:
        d = np.array(direction, dtype=np.float64)
        if d.shape != (n, 3) or not np.all(np.isfinite(d)):
            raise _core.InputError(f"direction must be a finite array of shape ({n}, 3), got shape {d.shape}")
        norm = np.linalg.norm(d, axis=1, keepdims=True)
        if np.any(norm == 0):
            raise _core.InputError(f"direction has a zero vector at vertex {int(np.flatnonzero(norm[:, 0] == 0)[0])}")
        d /= norm
    referenced = np.asarray(mesh.vertex_normals).any(axis=1)
    d[~referenced] = 0.0
    return sign, d


def _unit_magnitude(mode: str, mesh: _core.Mesh, thresholds: Optional[np.ndarray]) -> np.ndarray:
    if mode == "uniform":
        return np.ones(mesh.n_vertices)
    if mode == "roughness":
        return np.asarray(roughness(mesh))
    if mode == "jnd":
        return np.asarray(thresholds)
    raise _core.InputError(f"mode must be one of {', '.join(MODES)}, got {mode!r}")


def _check_beta(beta: float) -> float:
    # At most 1e6 times the modulation (beta = 1e308 put vertices near 1e307, with an overflow warning).
    return real("beta", beta, 0.0, 1e6)


def _pattern_thresholds(mesh, scene, sign, d, settings: JndSettings, progress):
    """jnd(v_i; rnd_i dir_i): each vertex's JND along the direction it moves (normal for the unmoved), and
    which of them saturated."""
    u = sign[:, None] * d
    still = ~u.any(axis=1)
    u[still] = np.asarray(mesh.vertex_normals)[still]
    u[still & ~u.any(axis=1)] = (0.0, 0.0, 1.0)  # unreferenced: any direction, the threshold is unused
    r = jnd(mesh, scene, direction=u, settings=settings, progress=progress)
    return np.array(r.threshold), np.array(r.saturated, dtype=bool)


def inject_noise(
    mesh: MeshLike,
    mode: str = "jnd",
    beta: float = 1.0,
    direction: Union[str, np.ndarray] = "normal",
    seed: int = 0,
    scene: SceneLike = None,
    settings: Optional[JndSettings] = None,
    progress=None,
    **conveniences,
) -> Noise:
    """Eqs. 16-17: displace every vertex by ``rnd * M(v) * dir``; ``M`` is ``beta`` ("uniform"),
    ``beta * roughness(v)`` ("roughness") or ``beta * jnd(v; rnd dir)`` ("jnd", under ``scene`` and
    the JND ``settings`` as in `jnd`, or their fields as keywords). ``direction`` and ``seed`` as in
    `noise_pattern`. The mesh is not modified."""
    mesh = as_mesh(mesh)
    settings = resolve(settings, JndSettings(), **conveniences)
    if mode not in MODES:
        raise _core.InputError(f"mode must be one of {', '.join(MODES)}, got {mode!r}")
    beta = _check_beta(beta)
    if mode == "jnd":
        warn_if_inward(mesh, "inject_noise", settings)
    sign, d = noise_pattern(mesh, direction, seed)
    thresholds, saturated = _pattern_thresholds(mesh, scene, sign, d, settings, progress) if mode == "jnd" else (None, None)
    magnitude = beta * _unit_magnitude(mode, mesh, thresholds)
    V = np.asarray(mesh.vertices, dtype=np.float64)
    displaced = V + (sign * magnitude)[:, None] * d
    return Noise(vertices=displaced, sign=sign, direction=d, magnitude=magnitude, mode=mode, beta=beta, seed=seed,
                 saturated=saturated)


@dataclass(frozen=True)
class NoiseCalibration:
    """The noise of one mode at visibility (S = 1): its ``beta``, the score measured there (``score``;
    NaN when not verified), and what it injects: MRMS and Hausdorff distance to the original, absolute
    and relative to the bounding-box diagonal."""

    mode: str
    beta: float
    score: float
    mrms: float
    mrms_relative: float
    hausdorff: float
    noise: Noise


def calibrate_noise(
    mesh: MeshLike,
    mode: Union[str, Iterable[str]] = "all",
    scene: SceneLike = None,
    direction: Union[str, np.ndarray] = "normal",
    seed: int = 0,
    settings: Optional[JndSettings] = None,
    p: float = 2.0,
    samples: Optional[int] = None,
    verify: bool = True,
    progress=None,
    **conveniences,
) -> Dict[str, NoiseCalibration]:
    """For each mode ("all": uniform, roughness, jnd), the beta at which the injected noise reaches
    S = 1 (the paper's Fig. 9 protocol with the model as observer) and the MRMS it then injects.
    All modes share the seed's pattern of signs and directions, hence one JND profile (under the JND
    ``settings``, or their fields as keywords). Returns {mode: NoiseCalibration}."""
    mesh = as_mesh(mesh)
    settings = resolve(settings, JndSettings(), **conveniences)
    modes = MODES if mode == "all" else ((mode,) if isinstance(mode, str) else tuple(mode))
    for m in modes:
        if m not in MODES:
            raise _core.InputError(f"mode must be one of {', '.join(MODES)} or 'all', got {m!r}")
    warn_if_inward(mesh, "calibrate_noise", settings)  # the thresholds, and the check, read the winding
    sign, d = noise_pattern(mesh, direction, seed)
    thresholds, saturated = _pattern_thresholds(mesh, scene, sign, d, settings, progress)
    moving = d.any(axis=1)
    V = np.asarray(mesh.vertices, dtype=np.float64)
    out = {}
    for m in modes:
        unit = _unit_magnitude(m, mesh, thresholds)
        s_unit = minkowski_score(np.where(moving, unit / thresholds, 0.0), p)
        # Roughness is an angle: below 1e-12 rad everywhere (a regular polyhedron) it is rounding, not shape.
        if not s_unit > 0 or (m == "roughness" and not np.max(unit, initial=0.0) > 1e-12):
            raise _core.InputError(f"{m} noise of any strength leaves the mesh unchanged (its modulation is 0 everywhere)")
        beta = 1.0 / s_unit
        magnitude = beta * unit
        noise = Noise(vertices=V + (sign * magnitude)[:, None] * d, sign=sign, direction=d, magnitude=magnitude,
                      mode=m, beta=beta, seed=seed, saturated=saturated if m == "jnd" else None)
        score = float("nan")
        if verify:
            with inward_checked():  # warned once, above, not once per mode
                score = visibility(mesh, noise.vertices, scene, p=p, settings=settings, probabilities=False).score
        dist = surface_distance(mesh, (noise.vertices, np.asarray(mesh.faces)), samples=samples, seed=seed)
        out[m] = NoiseCalibration(mode=m, beta=beta, score=score, mrms=dist.mrms, mrms_relative=dist.mrms / mesh.diagonal,
                                  hausdorff=dist.hausdorff, noise=noise)
    return out
