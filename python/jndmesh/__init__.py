"""jndmesh: will a geometric change to a 3D triangle mesh be visible?

The perceptual model of Nader et al., "Visual Contrast Sensitivity and Discrimination for 3D Meshes
and their Applications" (CGF 2016), on a C++17 core (OpenMesh, Eigen, OpenMP). This package adds the
Python conveniences; the computation lives in the compiled module ``jndmesh._core``.
"""

from ._core import (
    Adjacency,
    Cancelled,
    JndResult,
    EdgeAnalysis,
    FaceAnalysis,
    Error,
    InputError,
    InputIndexError,
    Mesh,
    MeshIOError,
    __version__,
    has_openmp,
    num_threads,
    set_num_threads,
    supported_extensions,
)
from . import data
from .jnd import GrazingBandLights, HemisphereLights, jnd
from .visibility import Visibility, visibility
from .model import (
    analyze,
    csf,
    csf_peak,
    detection_probability,
    discrimination,
    masking_slope,
    threshold,
    view_geometry,
)
from .scene import (
    BartenCSF,
    Camera,
    DalyMasking,
    DirectionalLight,
    Display,
    Masking,
    PointLight,
    Psychometric,
    SakrisonCSF,
    Scene,
    Viewer,
)

__all__ = [
    "Adjacency",
    "Cancelled",
    "JndResult",
    "jnd",
    "GrazingBandLights",
    "HemisphereLights",
    "Visibility",
    "visibility",
    "BartenCSF",
    "Camera",
    "DalyMasking",
    "DirectionalLight",
    "Display",
    "EdgeAnalysis",
    "FaceAnalysis",
    "Masking",
    "PointLight",
    "Psychometric",
    "SakrisonCSF",
    "Scene",
    "Viewer",
    "analyze",
    "csf",
    "csf_peak",
    "detection_probability",
    "discrimination",
    "masking_slope",
    "threshold",
    "view_geometry",
    "Error",
    "InputError",
    "InputIndexError",
    "Mesh",
    "MeshIOError",
    "__version__",
    "data",
    "has_openmp",
    "num_threads",
    "set_num_threads",
    "supported_extensions",
]
