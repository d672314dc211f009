"""Visibility of a distortion (paper Eqs. 18-19, MODEL_NOTES §9): each vertex's displacement divided by
its JND along the direction it actually moved, pooled by a Minkowski mean."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Union

import numpy as np

from . import _core
from .jnd import GrazingBandLights, HemisphereLights, jnd
from .model import SceneLike
from .scene import as_scene_dict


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
    """S = (mean ϑ^p)^(1/p) (Eq. 19) over all vertices, unmoved ones (ϑ = 0) included; computed as
    m (mean (ϑ/m)^p)^(1/p) with m the largest ϑ, which no p in [1, 1e6] over- or underflows."""
    p = check_minkowski_exponent(p)
    theta = np.asarray(theta, dtype=np.float64)
    if not theta.size:
        return 0.0
    if not np.all(np.isfinite(theta)) or np.any(theta < 0):
        raise _core.InputError("ϑ must be finite and non-negative")
    m = float(theta.max())
    return m * float(np.mean((theta / m) ** p) ** (1.0 / p)) if m > 0 else 0.0


def visibility(
    mesh: _core.Mesh,
    distorted: Union[np.ndarray, _core.Mesh],
    scene: SceneLike = None,
    p: float = 2.0,
    tau: float = 0.95,
    dark_faces: str = "count",
    lights: Optional[Union[GrazingBandLights, HemisphereLights]] = None,
    probabilities: bool = True,
    progress=None,
    unseen_faces: str = "count",
) -> Visibility:
    """How visible the change from ``mesh`` to ``distorted`` is.

    ``distorted`` is either the displaced vertex array (same connectivity, (N, 3)) or another mesh
    with any connectivity, in which case each reference vertex's closest point on its surface (libigl)
    stands for v'.

    ``lights``: None (the scene's light) or a light set for the light-independent JND (as in `jnd`).
    ``unseen_faces``: "count" (every face visible) or "ignore" the faces the camera does not see (as in `jnd`;
    `select_quantization` ignores them by default).
    ``probabilities=False`` skips the per-vertex detection probabilities (a second pass over the mesh)
    when only ϑ and S are needed.
    """
    V = np.asarray(mesh.vertices)
    if isinstance(distorted, _core.Mesh):
        try:
            import igl
        except ImportError as exc:  # pragma: no cover - the test environment has it
            raise ImportError("visibility() against another mesh needs libigl: pip install 'jndmesh[geometry]'") from exc

        _, _, closest = igl.point_mesh_squared_distance(V, np.asarray(distorted.vertices), np.asarray(distorted.faces))
        displaced = np.asarray(closest, dtype=np.float64)
    else:
        displaced = np.asarray(distorted, dtype=np.float64)
        if displaced.shape != V.shape:
            raise _core.InputError(f"displaced vertices must have shape {V.shape}, got {displaced.shape}")
        if not np.all(np.isfinite(displaced)):
            raise _core.InputError("displaced vertices contain non-finite values")
    p = check_minkowski_exponent(p)
    d = displaced - V
    mag = np.linalg.norm(d, axis=1)
    moved = mag > 0
    direction = np.where(moved[:, None], d / np.where(moved, mag, 1.0)[:, None], np.asarray(mesh.vertex_normals))
    result = jnd(mesh, scene, direction=direction, tau=tau, dark_faces=dark_faces, lights=lights, progress=progress,
                 unseen_faces=unseen_faces)
    thresholds = np.array(result.threshold)
    theta = np.where(moved, mag / thresholds, 0.0)
    score = minkowski_score(theta, p)
    prob = (np.asarray(_core.displacement_probabilities(mesh, d, as_scene_dict(scene), dark_faces, unseen_faces))
            if probabilities else None)
    return Visibility(theta=theta, score=score, probability=prob, threshold=thresholds, displaced=displaced, p=p)
