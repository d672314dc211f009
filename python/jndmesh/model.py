"""The perceptual model (paper §3-4): per-face analysis and the model functions, vectorized over
NumPy arrays. The computation is in C++; these functions only route the scene to it."""

from __future__ import annotations

import warnings

import numpy as np

from . import _core
from .meshlike import MeshLike, as_mesh
from .scene import SceneLike, as_scene_dict


def analyze(mesh: MeshLike, scene: SceneLike = None):
    """Analyze every face of ``mesh`` under ``scene`` (default: the paper's setup).

    Smooth and cell shading return a :class:`FaceAnalysis` (per face: contrast, brightest/darkest
    points and luminances, frequency, regularity, normalized contrast, threshold); flat shading
    returns an :class:`EdgeAnalysis` (the predecessor's per-edge model). Arrays are read-only views
    of C++ storage. The GIL is released while the C++ code runs.
    """
    mesh = as_mesh(mesh)
    d = as_scene_dict(scene)
    shading = (d or {}).get("shading", "smooth")
    result = _core.analyze_edges(mesh, d) if shading == "flat" else _core.analyze_faces(mesh, d)
    if result.energy_capped:
        warnings.warn(
            "the light's effective energy exceeds 1 and was capped at 1: a display cannot exceed its peak "
            "luminance (MODEL_NOTES §4)",
            RuntimeWarning,
            stacklevel=2,
        )
    return result


# The model's arguments, as the vectorized C++ functions take them: float arrays broadcastable together,
# each within the range where the fitted functions are defined (a frequency of 1e308 gave NaN, a
# negative regularity a slope outside Eq. 13's range, strings and complex numbers pybind11's TypeError).
_RANGES = {"f": (0.0, 1e6), "l": (1e-6, 1e8), "r": (0.0, 1e6), "c": (0.0, 1e6), "dc": (0.0, 1e6), "T": (0.0, None)}


def _args(**values) -> list:
    arrays = []
    for name, v in values.items():
        try:
            raw = np.asarray(v)
            if raw.dtype.kind not in "iuf":  # strings ('1' converts), bools, complex, objects
                raise TypeError
            a = raw.astype(np.float64)
        except (TypeError, ValueError, OverflowError):
            raise _core.InputError(f"{name} must be a number or an array of numbers, got {v!r}") from None
        if not np.all(np.isfinite(a)):
            raise _core.InputError(f"{name} must hold finite real numbers")
        lo, hi = _RANGES[name]
        if np.any(a < lo) or (hi is not None and np.any(a > hi)):
            raise _core.InputError(f"{name} must lie in [{lo:g}, {'inf' if hi is None else format(hi, 'g')}]")
        arrays.append(a if a.ndim else float(a))
    try:
        np.broadcast_shapes(*(np.shape(a) for a in arrays))
    except ValueError:
        raise _core.InputError(f"{', '.join(values)} have shapes that do not broadcast: "
                               f"{', '.join(str(np.shape(a)) for a in arrays)}") from None
    return arrays


def csf(f, l, scene: SceneLike = None) -> np.ndarray:
    """Barten contrast sensitivity (Eq. 9) at frequency f (cpd) and global luminance l (cd/m²)."""
    return _core.csf(*_args(f=f, l=l), as_scene_dict(scene))


def csf_peak(l: float, scene: SceneLike = None) -> tuple:
    """(peak frequency, peak sensitivity) of the CSF at luminance l."""
    (l,) = _args(l=l)
    if not isinstance(l, float):
        raise _core.InputError("csf_peak takes one luminance")
    return _core.csf_peak(l, as_scene_dict(scene))


def masking_slope(r, scene: SceneLike = None) -> np.ndarray:
    """Masking slope s(r) (Eq. 13)."""
    return _core.masking_slope(*_args(r=r), as_scene_dict(scene))


def discrimination(c, r, scene: SceneLike = None) -> np.ndarray:
    """Normalized discrimination threshold dis(ĉ, r) (Eq. 13), ĉ the normalized contrast."""
    return _core.discrimination(*_args(c=c, r=r), as_scene_dict(scene))


def threshold(c, f, l, r, scene: SceneLike = None) -> np.ndarray:
    """Contrast threshold T(c, f, l, r) = dis(c · csf(f, l), r) / csf(f, l) (Eq. 14)."""
    return _core.threshold(*_args(c=c, f=f, l=l, r=r), as_scene_dict(scene))


def detection_probability(dc, T, scene: SceneLike = None) -> np.ndarray:
    """Probability of detecting a contrast change dc against threshold T (Eq. 15)."""
    return _core.detection_probability(*_args(dc=dc, T=T), as_scene_dict(scene))


def view_geometry(mesh: MeshLike, scene: SceneLike = None) -> dict:
    """Camera position (fitted when unset), pixels per cm and per degree, frequency clamps."""
    mesh = as_mesh(mesh)
    return _core.view_geometry(mesh, as_scene_dict(scene))
