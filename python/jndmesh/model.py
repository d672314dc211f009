"""The perceptual model (paper §3-4): per-face analysis and the model functions, vectorized over
NumPy arrays. The computation is in C++; these functions only route the scene to it."""

from __future__ import annotations

import warnings
from typing import Optional, Union

import numpy as np

from . import _core
from .scene import Scene, as_scene_dict

SceneLike = Optional[Union[Scene, dict]]


def analyze(mesh: _core.Mesh, scene: SceneLike = None):
    """Analyze every face of ``mesh`` under ``scene`` (default: the paper's setup).

    Smooth and cell shading return a :class:`FaceAnalysis` (per face: contrast, brightest/darkest
    points and luminances, frequency, regularity, normalized contrast, threshold); flat shading
    returns an :class:`EdgeAnalysis` (the predecessor's per-edge model). Arrays are read-only views
    of C++ storage. The GIL is released while the C++ code runs.
    """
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


def csf(f, l, scene: SceneLike = None) -> np.ndarray:
    """Barten contrast sensitivity (Eq. 9) at frequency f (cpd) and global luminance l (cd/m²)."""
    return _core.csf(f, l, as_scene_dict(scene))


def csf_peak(l: float, scene: SceneLike = None) -> tuple:
    """(peak frequency, peak sensitivity) of the CSF at luminance l."""
    return _core.csf_peak(l, as_scene_dict(scene))


def masking_slope(r, scene: SceneLike = None) -> np.ndarray:
    """Masking slope s(r) (Eq. 13)."""
    return _core.masking_slope(r, as_scene_dict(scene))


def discrimination(c, r, scene: SceneLike = None) -> np.ndarray:
    """Normalized discrimination threshold dis(ĉ, r) (Eq. 13), ĉ the normalized contrast."""
    return _core.discrimination(c, r, as_scene_dict(scene))


def threshold(c, f, l, r, scene: SceneLike = None) -> np.ndarray:
    """Contrast threshold T(c, f, l, r) = dis(c · csf(f, l), r) / csf(f, l) (Eq. 14)."""
    return _core.threshold(c, f, l, r, as_scene_dict(scene))


def detection_probability(dc, T, scene: SceneLike = None) -> np.ndarray:
    """Probability of detecting a contrast change dc against threshold T (Eq. 15)."""
    return _core.detection_probability(dc, T, as_scene_dict(scene))


def view_geometry(mesh: _core.Mesh, scene: SceneLike = None) -> dict:
    """Camera position (fitted when unset), pixels per cm and per degree, frequency clamps."""
    return _core.view_geometry(mesh, as_scene_dict(scene))
