"""The JND profile (paper §5.1, MODEL_NOTES §7): per-vertex visibility thresholds of displacements.

Two searches (the fast default and the reference), with the scene's own light or light-independent (the
minimum over a deterministic set of lights around each vertex normal).
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType
from typing import Callable, List, Optional, Sequence, Union

import numpy as np

from . import _core
from .model import SceneLike
from .scene import as_scene_dict

#: The search's defaults, from C++ (JndOptions): tau, and the grid of MODEL_NOTES §7 (scan_start and
#: scan_end relative to the bounding-box diagonal, bisection_tolerance relative to the bracket's end).
jnd_defaults = MappingProxyType(dict(_core.jnd_defaults))


@dataclass(frozen=True)
class GrazingBandLights:
    """n directional lights in a near-grazing band around each vertex normal: polar angle in
    [lo, hi] x phi_max, stratified; golden-angle azimuths (MODEL_NOTES §7, the predecessor's practical
    choice). phi_max = pi/2 - the largest angle between the vertex normal and its two-ring's vertex
    normals, so the band never puts the terminator inside the two-ring; then ``refine`` lights around the
    best one (rotated about the normal by multiples of 2 pi / (n refine)) sharpen the minimum
    (``light_index`` n + k). docs/model.md, "Agreement with the paper", measures both choices."""

    n: int = 64
    lo: float = 0.80
    hi: float = 0.85
    refine: int = 8

    def to_dict(self) -> dict:
        return {"type": "band", "n": self.n, "lo": self.lo, "hi": self.hi, "refine": self.refine}


@dataclass(frozen=True)
class HemisphereLights:
    """n directional lights on a stratified (spherical Fibonacci) hemisphere around each vertex normal."""

    n: int = 64

    def to_dict(self) -> dict:
        return {"type": "hemisphere", "n": self.n}


def jnd(
    mesh: _core.Mesh,
    scene: SceneLike = None,
    direction: Union[str, np.ndarray] = "normal",
    tau: float = 0.95,
    dark_faces: str = "count",
    progress: Optional[Callable[[int, int], Optional[bool]]] = None,
    lights: Optional[Union[GrazingBandLights, HemisphereLights]] = None,
    search: str = "fast",
    vertices: Optional[np.ndarray] = None,
    scan_start: Optional[float] = None,
    scan_end: Optional[float] = None,
    bisection_tolerance: Optional[float] = None,
    unseen_faces: str = "count",
) -> _core.JndResult:
    """Per-vertex threshold: the smallest displacement along ``direction`` (each vertex's normal, or
    an (N, 3) array of directions) detected with probability ``tau``, in scene units.

    ``dark_faces``: "count" (the paper's model) or "ignore" faces fully unlit before the move.
    ``unseen_faces``: "count" (every face visible, an interactive viewer) or "ignore" the faces the
    scene's camera sees from behind or edge-on (a fixed view; docs/model.md, "Agreement with the paper").
    ``lights``: None (the scene's light), or GrazingBandLights(n) / HemisphereLights(n) for the
    light-independent threshold, the minimum over the set (their energy is the scene light's);
    ``result.light_index`` names the light that gave it.
    ``search``: "fast" (default) or "reference". Both find the first crossing of tau on the scan grid
    of MODEL_NOTES §7 and bisect its bracket to 1e-4 through the same midpoints; the reference
    evaluates every light at every step, the fast search only the lights and faces that bounds cannot
    rule out (the same thresholds, to rounding). ``result.search`` tells which ran and
    ``result.evaluations`` how many light-steps it evaluated.
    ``vertices``: only these vertex indices (1-D integers; default every vertex): the result then holds one
    entry per listed vertex, in that order, each the threshold the whole profile gives that vertex
    (``direction`` still has one row per mesh vertex).
    ``scan_start``, ``scan_end`` (relative to the bounding-box diagonal D) and ``bisection_tolerance``
    (relative bracket width) are the search grid of MODEL_NOTES §7, with 0 < scan_start < scan_end <= 1
    and bisection_tolerance in [1e-12, 1); None keeps the default (``jndmesh.jnd_defaults``: 1e-6, 0.1
    and 1e-4). The threshold is defined on that grid, so other
    values give other thresholds (a coarser tolerance: thresholds up to that much above the default's).
    ``progress(done, total)`` is called now and then; returning False raises jndmesh.Cancelled.
    Ctrl-C stops the computation promptly (KeyboardInterrupt). The GIL is released meanwhile.
    """
    return jnd_many(mesh, scene, [direction], tau, dark_faces, progress, lights, search, vertices,
                    scan_start, scan_end, bisection_tolerance, unseen_faces)[0]


def jnd_many(
    mesh: _core.Mesh,
    scene: SceneLike = None,
    directions: Sequence[Union[str, np.ndarray]] = ("normal",),
    tau: float = 0.95,
    dark_faces: str = "count",
    progress: Optional[Callable[[int, int], Optional[bool]]] = None,
    lights: Optional[Union[GrazingBandLights, HemisphereLights]] = None,
    search: str = "fast",
    vertices: Optional[np.ndarray] = None,
    scan_start: Optional[float] = None,
    scan_end: Optional[float] = None,
    bisection_tolerance: Optional[float] = None,
    unseen_faces: str = "count",
) -> List[_core.JndResult]:
    """The JND profile along each of several direction fields (each "normal" or an (N, 3) array), one
    result per field, each equal to its own ``jnd`` call (``evaluations`` aside, which can be lower). Under a light set the fast search computes
    what does not depend on the direction (the light set, the faces' initial contrasts, regularities and
    frequencies) once per vertex, so k fields cost less than k profiles (the quantization search
    evaluates two levels so). Other arguments as for ``jnd``."""
    fields = [_direction_field(d, mesh.n_vertices) for d in directions]
    if not fields:
        raise _core.InputError("directions must name at least one direction field")
    tau = _number("tau", tau)
    if not 0.0 < tau < 1.0:
        raise _core.InputError(f"tau must be in (0, 1), got {tau}")
    for name, value in (("dark_faces", dark_faces), ("search", search), ("unseen_faces", unseen_faces)):
        if not isinstance(value, str):
            raise _core.InputError(f"{name} must be a string, got {value!r}")
    if lights is not None and not isinstance(lights, (GrazingBandLights, HemisphereLights)):
        raise _core.InputError(f"lights must be None, GrazingBandLights or HemisphereLights, got {lights!r}")
    if vertices is not None:
        vertices = _vertex_indices(vertices, mesh.n_vertices)
    light_set = None if lights is None else lights.to_dict()
    grid = {name: _number(name, value) for name, value in
            (("scan_start", scan_start), ("scan_end", scan_end), ("bisection_tolerance", bisection_tolerance))
            if value is not None}  # the C++ search checks their ranges
    return _core.jnd_many(mesh, as_scene_dict(scene), fields, tau, dark_faces, progress, light_set, search, vertices, grid,
                          unseen_faces)


def _number(name: str, value) -> float:
    """``value`` as a float, or InputError (bools, strings, None and ints too large for a float included)."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise _core.InputError(f"{name} must be a number, got {value!r}")
    try:
        return float(value)
    except OverflowError:
        raise _core.InputError(f"{name} must be a finite number, got {value!r}") from None


def _direction_field(direction, n: int) -> Optional[np.ndarray]:
    """None for "normal", else the (n, 3) float64 array, or InputError."""
    if isinstance(direction, str):
        if direction != "normal":
            raise _core.InputError(f"direction must be 'normal' or an (N, 3) array, got {direction!r}")
        return None
    a = np.asarray(direction, dtype=np.float64)
    if a.shape != (n, 3):
        raise _core.InputError(f"direction must have shape ({n}, 3), got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise _core.InputError("direction has non-finite values")
    return a


def _vertex_indices(vertices, n: int) -> np.ndarray:
    """``vertices`` as int32 indices into a mesh of ``n`` vertices, or InputError."""
    a = np.asarray(vertices)
    if a.ndim != 1 or (a.size and a.dtype.kind not in "iu"):
        raise _core.InputError(f"vertices must be a 1-D array of integer vertex indices, got shape {a.shape} dtype {a.dtype}")
    bad = np.flatnonzero((a < 0) | (a >= n))
    if bad.size:
        raise _core.InputError(f"vertices[{bad[0]}] = {a[bad[0]]} is not a vertex index (the mesh has {n} vertices)")
    return np.ascontiguousarray(a, dtype=np.int32)
