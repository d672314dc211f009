"""Visibility of a distortion (paper Eqs. 18-19, MODEL_NOTES §9): each vertex's displacement divided by
its JND along the direction it actually moved, pooled by a Minkowski mean."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Union

import numpy as np

from . import _core
from .meshlike import MeshLike, as_mesh, is_mesh_like
from .orientation import warn_if_inward
from .extras import require
from .scene import SceneLike, as_scene_dict
from .settings import JndSettings, resolve


@dataclass(frozen=True)
class Visibility:
    """theta: per-vertex ϑ = |v' - v| / jnd(v; direction of v' - v) (0 for an unmoved vertex);
    score: S = (mean ϑ^p)^(1/p), S <= 1 meaning invisible; probability: each vertex's detection
    probability under the scene's own light, moved alone (None when not asked for); threshold: the JND along each vertex's
    displacement (the vertex normal's for an unmoved vertex); displaced: v'."""

    theta: np.ndarray
    score: float
    probability: Optional[np.ndarray]
    threshold: np.ndarray
    displaced: np.ndarray
    p: float

    @property
    def visible(self) -> bool:
        return self.score > 1.0


def check_minkowski_exponent(p) -> float:
    """``p`` as a float in [1, 1e6], or InputError: below 1 the pooling is no mean of the kind Eq. 19
    intends (p -> 0 sends S to 0 whatever the distortion: every level "invisible"), and ϑ^p is formed
    scaled by the largest ϑ, so no finite p overflows."""
    if isinstance(p, (bool, np.bool_)) or not isinstance(p, (int, float, np.integer, np.floating)):
        raise _core.InputError(f"the Minkowski exponent p must be a number, got {p!r}")
    try:
        p = float(p)
    except OverflowError:
        raise _core.InputError(f"the Minkowski exponent p must be in [1, 1e6], got {p!r}") from None
    if not (1.0 <= p <= 1e6):
        raise _core.InputError(f"the Minkowski exponent p must be in [1, 1e6], got {p!r}")
    return p


def minkowski_score(theta: np.ndarray, p: float = 2.0) -> float:
    """S = (mean ϑ^p)^(1/p) (Eq. 19) over all vertices, unmoved ones (ϑ = 0) included; computed (in C++,
    ``jndmesh::minkowski_score``) as m (mean (ϑ/m)^p)^(1/p) with m the largest ϑ, which no p in
    [1, 1e6] over- or underflows."""
    p = check_minkowski_exponent(p)
    try:
        theta = np.asarray(theta, dtype=np.float64).ravel()
    except (TypeError, ValueError):
        raise _core.InputError("ϑ must be an array of numbers") from None
    return _core.minkowski_score(theta, p)


def visibility(
    mesh: MeshLike,
    distorted: Union[np.ndarray, _core.Mesh],
    scene: SceneLike = None,
    p: float = 2.0,
    settings: Optional[JndSettings] = None,
    probabilities: bool = True,
    progress=None,
    **conveniences,
) -> Visibility:
    """How visible the change from ``mesh`` to ``distorted`` is.

    ``distorted`` is either the displaced vertex array (same connectivity, (N, 3)) or another mesh
    with any connectivity, in which case each reference vertex's closest point on its surface (libigl)
    stands for v'.

    ``settings``: the JND's :class:`JndSettings` (default ``JndSettings()``: the scene's light, every face
    counted; `select_quantization` ignores the faces the camera does not see), or its fields as keywords.
    ``probabilities=False`` skips the per-vertex detection probabilities (a second pass over the mesh)
    when only ϑ and S are needed.
    """
    mesh = as_mesh(mesh)
    settings = resolve(settings, JndSettings(), **conveniences)
    warn_if_inward(mesh, "visibility", settings)
    V = np.asarray(mesh.vertices)
    if is_mesh_like(distorted):
        distorted = as_mesh(distorted, "distorted")
        require("geometry", "visibility() against another mesh")
        import igl

        _, _, closest = igl.point_mesh_squared_distance(V, np.asarray(distorted.vertices), np.asarray(distorted.faces))
        displaced = np.asarray(closest, dtype=np.float64)
    else:
        displaced = np.asarray(distorted, dtype=np.float64)
        if displaced.shape != V.shape:
            raise _core.InputError(f"displaced vertices must have shape {V.shape}, got {displaced.shape}")
        if not np.all(np.isfinite(displaced)):
            raise _core.InputError("displaced vertices contain non-finite values")
    p = check_minkowski_exponent(p)
    # ϑ, the thresholds along each displacement and S: jndmesh::visibility (Eqs. 18-19), in C++.
    v = _core.visibility(mesh, displaced, as_scene_dict(scene), settings.to_dict(), p, progress)
    theta, thresholds, score = np.asarray(v["theta"]), np.asarray(v["threshold"]), float(v["score"])
    d = displaced - V
    prob = (np.asarray(_core.displacement_probabilities(mesh, d, as_scene_dict(scene), settings.to_dict()))
            if probabilities else None)
    return Visibility(theta=theta, score=score, probability=prob, threshold=thresholds, displaced=displaced, p=p)
