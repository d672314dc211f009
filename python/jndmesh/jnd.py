"""The JND profile (paper §5.1, MODEL_NOTES §7): per-vertex visibility thresholds of displacements.

Two searches (the fast default and the reference), with the scene's own light or light-independent (the
minimum over a deterministic set of lights around each vertex normal).
"""

from __future__ import annotations

from types import MappingProxyType
from typing import Callable, List, Optional, Sequence, Union

import numpy as np

from . import _core
from .meshlike import MeshLike, as_mesh
from .lights import GrazingBandLights, HemisphereLights  # noqa: F401 - their home before lights.py
from .scene import SceneLike, as_scene_dict
from .settings import JndSettings, resolve

#: The settings' defaults, from C++ (jndmesh::JndSettings): tau, dark_faces, unseen_faces, lights, search
#: and the grid of MODEL_NOTES §7 (scan_start and scan_end relative to the bounding-box diagonal,
#: bisection_tolerance relative to the bracket's end). ``JndSettings()`` holds the same values.
jnd_defaults = MappingProxyType(dict(_core.jnd_defaults))


def jnd(
    mesh: MeshLike,
    scene: SceneLike = None,
    direction: Union[str, np.ndarray] = "normal",
    settings: Optional[JndSettings] = None,
    progress: Optional[Callable[[int, int], Optional[bool]]] = None,
    vertices: Optional[np.ndarray] = None,
    **conveniences,
) -> _core.JndResult:
    """Per-vertex threshold: the smallest displacement along ``direction`` (each vertex's normal, or
    an (N, 3) array of directions) detected with probability ``settings.tau``, in scene units.

    ``settings``: a :class:`JndSettings` (default ``JndSettings()``): tau, dark_faces, unseen_faces,
    lights (None: the scene's light; GrazingBandLights / HemisphereLights: the light-independent
    threshold, the minimum over the set, whose energy is the scene light's; ``result.light_index`` names
    the light that gave it), search, and the scan grid. Its fields may also be given as keywords
    (``jnd(mesh, scene, tau=0.9, lights=GrazingBandLights())``), which replace those of ``settings``.
    ``search``: "fast" (default) or "reference". Both find the first crossing of tau on the scan grid
    of MODEL_NOTES §7 and bisect its bracket to 1e-4 through the same midpoints; the reference
    evaluates every light at every step, the fast search only the lights and faces that bounds cannot
    rule out (the same thresholds, to rounding). ``result.search`` tells which ran and
    ``result.evaluations`` how many light-steps it evaluated.
    ``vertices``: only these vertex indices (1-D integers; default every vertex): the result then holds one
    entry per listed vertex, in that order, each the threshold the whole profile gives that vertex
    (``direction`` still has one row per mesh vertex).
    The grid (scan_start, scan_end relative to the bounding-box diagonal D, bisection_tolerance
    relative to the bracket) needs 0 < scan_start < scan_end <= 1 and bisection_tolerance in [1e-12, 1);
    the threshold is defined on it, so other values give other thresholds.
    ``progress(done, total)`` is called now and then; returning False raises jndmesh.Cancelled.
    Ctrl-C stops the computation promptly (KeyboardInterrupt). The GIL is released meanwhile.
    """
    mesh = as_mesh(mesh)
    return jnd_many(mesh, scene, [direction], settings, progress, vertices, **conveniences)[0]


def jnd_many(
    mesh: MeshLike,
    scene: SceneLike = None,
    directions: Sequence[Union[str, np.ndarray]] = ("normal",),
    settings: Optional[JndSettings] = None,
    progress: Optional[Callable[[int, int], Optional[bool]]] = None,
    vertices: Optional[np.ndarray] = None,
    **conveniences,
) -> List[_core.JndResult]:
    """The JND profile along each of several direction fields (each "normal" or an (N, 3) array), one
    result per field, each equal to its own ``jnd`` call (``evaluations`` aside, which can be lower).
    Under a light set the fast search computes what does not depend on the direction (the light set,
    the faces' initial contrasts, regularities and frequencies) once per vertex, so k fields cost less
    than k profiles (the quantization search evaluates two levels so). Other arguments as for ``jnd``."""
    mesh = as_mesh(mesh)
    settings = resolve(settings, JndSettings(), **conveniences)
    if isinstance(directions, (str, np.ndarray)) or not hasattr(directions, "__iter__"):
        raise _core.InputError(f"directions must be a sequence of direction fields, got {type(directions).__name__}")
    fields = [_direction_field(d) for d in directions]
    if not fields:
        raise _core.InputError("directions must name at least one direction field")
    return _core.jnd_many(mesh, as_scene_dict(scene), fields, settings.to_dict(), progress, vertices)


def _direction_field(direction):
    """None for "normal", else the array as given (C++ checks its shape and values), or InputError."""
    if isinstance(direction, str):
        if direction != "normal":
            raise _core.InputError(f"direction must be 'normal' or an (N, 3) array, got {direction!r}")
        return None
    return direction
