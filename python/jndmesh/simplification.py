"""Perceptual simplification (the paper's supplementary material, MODEL_NOTES §9) on the C++ core
(``simplification.hpp``, OpenMesh's Decimater with a module of ours): edge collapses allowed only while
every original vertex stays within its JND of the simplified surface, ordered by quadric error relative
to the local JND.

The JND budget of a vertex is the smaller of its thresholds along +normal and -normal (the surface moves
mostly along the normal; a threshold is direction-dependent, MODEL_NOTES §9). The result is then measured
with `visibility` against the original (closest points on the simplified surface); if its score exceeds 1
(a vertex pulled sideways, whose JND along that direction is smaller), the simplification is redone with
a smaller margin; without a target face count, the margin is then widened while S stays <= 1, so that
the result removes as much as stays invisible as a whole (S pools the vertices).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import List, Optional

import numpy as np

from . import _core
from .meshlike import MeshLike, as_mesh
from ._checks import integer, real
from .jnd import jnd
from .scene import SceneLike
from .settings import JndSettings, resolve
from .orientation import inward_checked, warn_if_inward
from .visibility import visibility

_D = _core.simplify_defaults


@dataclass(frozen=True)
class Simplification:
    """``mesh``: the simplified mesh; ``score``: its visibility S against the original (NaN when not
    verified); ``margin``: the fraction of the JND finally allowed; ``attempts``: margins tried;
    ``thresholds``: the per-vertex JND budget used; ``seconds``: C++ time of the last decimation."""

    mesh: _core.Mesh
    score: float
    margin: float
    attempts: List[float]
    thresholds: np.ndarray
    seconds: float


def normal_jnd(mesh: MeshLike, scene: SceneLike = None, settings: Optional[JndSettings] = None, progress=None,
               **conveniences) -> np.ndarray:
    """Per-vertex min(jnd along +n, jnd along -n)."""
    mesh = as_mesh(mesh)
    settings = resolve(settings, JndSettings(), **conveniences)
    n = np.asarray(mesh.vertex_normals, dtype=np.float64).copy()
    n[~n.any(axis=1)] = (0.0, 0.0, 1.0)
    up = np.asarray(jnd(mesh, scene, direction=n, settings=settings, progress=progress).threshold)
    down = np.asarray(jnd(mesh, scene, direction=-n, settings=settings, progress=progress).threshold)
    return np.minimum(up, down)


def simplify(
    mesh: MeshLike,
    scene: SceneLike = None,
    target_faces: Optional[int] = None,
    settings: Optional[JndSettings] = None,
    margin: float = _D["margin"],
    max_normal_deviation_deg: float = _D["max_normal_deviation_deg"],
    verify: bool = True,
    max_attempts: int = 8,
    progress=None,
    **conveniences,
) -> Simplification:
    """Remove as many faces as stay invisible (or down to ``target_faces``, never past margin x JND).

    With ``verify`` the result's score S against the original (Eq. 19, closest points) is measured: while
    S > 1 the margin shrinks by 0.7 and the decimation runs again; without a target, the margin then
    widens (doubling, then bisecting) while S stays <= 1, keeping the smallest invisible result
    (``max_attempts`` decimations in all). ``settings``: the JND's (default ``JndSettings()``), or its
    fields as keywords."""
    mesh = as_mesh(mesh)
    settings = resolve(settings, JndSettings(), **conveniences)
    # A bound on the decimations: max_attempts = 10**30 ran the retry loop past any time limit.
    max_attempts = integer("max_attempts", max_attempts, 1, 64)
    margin = real("margin", margin, 0.0, 100.0, lo_open=True)  # 1e308 returned a visible 4-face mesh
    max_normal_deviation_deg = real("max_normal_deviation_deg", max_normal_deviation_deg, 0.0, 180.0)
    if target_faces is not None and (isinstance(target_faces, bool) or not isinstance(target_faces, (int, np.integer))
                                     or not 1 <= target_faces <= 2**62):
        raise _core.InputError(f"target_faces must be an integer in [1, 2**62], got {target_faces!r}")
    warn_if_inward(mesh, "simplify", settings)  # the thresholds, and the check, read the winding
    thresholds = normal_jnd(mesh, scene, settings, progress)
    attempts: List[float] = []

    def attempt(m: float):
        attempts.append(m)
        d = _core.simplify(mesh, thresholds, int(target_faces or 0), m, float(max_normal_deviation_deg))
        out = _core.Mesh(d["vertices"], d["faces"])
        score = float("nan")
        if verify:
            with inward_checked():  # warned once, above, not once per attempt
                score = visibility(mesh, out, scene, settings=settings, probabilities=False).score
        return out, score, d["seconds"]

    budget = max_attempts
    m = float(margin)
    best = attempt(m)
    best_m = m
    # Too visible (a vertex pulled sideways): shrink the margin until S <= 1.
    while verify and best[1] > 1.0 and len(attempts) < budget:
        m *= 0.7
        best, best_m = attempt(m), m
    if verify and target_faces is None and best[1] <= 1.0:
        # Each vertex within its JND pools to S well below 1: widen the margin while S stays <= 1
        # (doubling, then bisecting), keeping the smallest invisible result.
        lo, hi = best_m, None
        while len(attempts) < budget:
            trial = 2.0 * lo if hi is None else 0.5 * (lo + hi)
            r = attempt(trial)
            if r[1] <= 1.0 and r[0].n_faces <= best[0].n_faces:
                best, best_m, lo = r, trial, trial
            else:
                hi = trial
    return Simplification(mesh=best[0], score=best[1], margin=best_m, attempts=attempts, thresholds=thresholds,
                          seconds=best[2])


def quadric_decimate(mesh: MeshLike, target_faces: int,
                     max_normal_deviation_deg: float = _D["max_normal_deviation_deg"]) -> _core.Mesh:
    """Plain quadric-error decimation (OpenMesh's ModQuadricT) to ``target_faces``: the baseline."""
    mesh = as_mesh(mesh)
    target_faces = integer("target_faces", target_faces, 1, 2**62)
    max_normal_deviation_deg = real("max_normal_deviation_deg", max_normal_deviation_deg, 0.0, 180.0)
    d = _core.quadric_decimate(mesh, target_faces, max_normal_deviation_deg)
    return _core.Mesh(d["vertices"], d["faces"])
