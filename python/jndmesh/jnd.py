"""The JND profile (paper §5.1, MODEL_NOTES §7): per-vertex visibility thresholds of displacements.

This first version is the reference search with the scene's own light; the fast mode, light-
independent thresholds (light sets) and distortion visibility come next (see the issue tracker).
"""

from __future__ import annotations

from typing import Callable, Optional, Union

import numpy as np

from . import _core
from .model import SceneLike
from .scene import as_scene_dict


def jnd(
    mesh: _core.Mesh,
    scene: SceneLike = None,
    direction: Union[str, np.ndarray] = "normal",
    tau: float = 0.95,
    dark_faces: str = "count",
    progress: Optional[Callable[[int, int], Optional[bool]]] = None,
) -> _core.JndResult:
    """Per-vertex threshold: the smallest displacement along ``direction`` (each vertex's normal, or
    an (N, 3) array of directions) detected with probability ``tau``, in scene units.

    ``dark_faces``: "count" (the paper's model) or "ignore" faces fully unlit before the move.
    ``progress(done, total)`` is called now and then; returning False raises jndmesh.Cancelled.
    Ctrl-C stops the computation promptly (KeyboardInterrupt). The GIL is released meanwhile.
    """
    directions = None
    if isinstance(direction, str):
        if direction != "normal":
            raise _core.InputError(f"direction must be 'normal' or an (N, 3) array, got {direction!r}")
    else:
        directions = np.asarray(direction, dtype=np.float64)
        if directions.shape != (mesh.n_vertices, 3):
            raise _core.InputError(f"direction must have shape ({mesh.n_vertices}, 3), got {directions.shape}")
        if not np.all(np.isfinite(directions)):
            raise _core.InputError("direction has non-finite values")
    if not 0.0 < tau < 1.0:
        raise _core.InputError(f"tau must be in (0, 1), got {tau}")
    return _core.jnd_reference(mesh, as_scene_dict(scene), directions, float(tau), dark_faces, progress)
