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
    OutOfMemoryError,
    __version__,
    available_memory,
    has_openmp,
    num_threads,
    set_num_threads,
    supported_extensions,
)
from . import data
from .extras import MissingExtra
from .meshlike import MeshLike, as_mesh
from .orientation import InwardFacesWarning, orient_outward, points_inward, signed_volume
from .lights import GrazingBandLights, HemisphereLights, LightSet
from .settings import JndSettings
from .jnd import jnd, jnd_defaults, jnd_many
from .visibility import Visibility, minkowski_score, visibility
from .distance import SurfaceDistance, hausdorff, mrms, sample_surface, surface_distance
from .noise import Noise, NoiseCalibration, angle_deficit, calibrate_noise, inject_noise, noise_pattern, roughness
from .quantization import QuantizationGrid, QuantizationResult, quantization_grid, quantize, select_quantization
from .draco import DracoResult, draco_roundtrip, encode_draco
from .subdivision import Subdivision, adaptive_subdivide, normalized_contrast
from .simplification import Simplification, normal_jnd, quadric_decimate, simplify
from .render import rasterize, render
from . import batch, gltf, plots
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
    "InwardFacesWarning",
    "orient_outward",
    "points_inward",
    "signed_volume",
    "Adjacency",
    "Cancelled",
    "JndResult",
    "jnd",
    "jnd_defaults",
    "jnd_many",
    "GrazingBandLights",
    "JndSettings",
    "LightSet",
    "HemisphereLights",
    "Visibility",
    "visibility",
    "minkowski_score",
    "SurfaceDistance",
    "hausdorff",
    "mrms",
    "sample_surface",
    "surface_distance",
    "Noise",
    "NoiseCalibration",
    "angle_deficit",
    "calibrate_noise",
    "inject_noise",
    "noise_pattern",
    "roughness",
    "QuantizationGrid",
    "QuantizationResult",
    "quantization_grid",
    "quantize",
    "select_quantization",
    "DracoResult",
    "draco_roundtrip",
    "encode_draco",
    "Subdivision",
    "adaptive_subdivide",
    "normalized_contrast",
    "Simplification",
    "normal_jnd",
    "quadric_decimate",
    "simplify",
    "rasterize",
    "render",
    "batch",
    "plots",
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
    "MissingExtra",
    "MeshLike",
    "as_mesh",
    "InputIndexError",
    "Mesh",
    "MeshIOError",
    "OutOfMemoryError",
    "__version__",
    "available_memory",
    "data",
    "has_openmp",
    "num_threads",
    "set_num_threads",
    "supported_extensions",
]
