"""Perceptually adaptive subdivision (paper §5.3, Eq. 20, MODEL_NOTES §9), on the C++ core
(``subdivision.hpp``): refine the faces whose normalized contrast ``c · csf(f, l)`` exceeds 1, new vertices
placed by Phong tessellation (alpha = 3/4) with interpolated normals, red-green refinement (conforming,
crack-free), until no face is visible or the face budget is reached. ``criterion="contour"`` refines the
contour faces larger than ``contour_pixels`` on screen instead (the comparison of the paper).

The camera and luminance stay those of the input mesh (a refined mesh's bounding box changes a little).
The result is meant to be shaded with the normals Phong tessellation carried (``Subdivision.normals``),
and each round judges the faces with them; see ``subdivision.hpp`` for why not with normals recomputed
from the tessellated geometry.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, List, Optional

import numpy as np

from . import _core
from .meshlike import MeshLike, as_mesh
from .orientation import warn_if_inward
from ._checks import real
from .scene import SceneLike
from .scene import as_scene_dict

_D = _core.subdivision_defaults


@dataclass(frozen=True)
class Subdivision:
    """The refined ``mesh``; ``normals``: the normals Phong tessellation carried (the input's,
    interpolated for new vertices); ``faces_per_round`` (the input's count first); ``budget_reached``;
    ``selected_faces``: faces the criterion still selects (0 when done); ``visible_faces``: faces with
    c · csf > 1, sub-pixel ones included; ``seconds`` of C++ work."""

    mesh: _core.Mesh
    normals: np.ndarray
    faces_per_round: List[int]
    rounds: int
    budget_reached: bool
    selected_faces: int
    visible_faces: int
    seconds: float


def adaptive_subdivide(
    mesh: MeshLike,
    scene: SceneLike = None,
    max_faces: Optional[int] = None,
    criterion: str = "visibility",
    max_rounds: int = _D["max_rounds"],
    alpha: float = _D["alpha"],
    contour_pixels: float = _D["contour_pixels"],
    min_pixels: float = _D["min_pixels"],
    progress: Optional[Callable[[int, int], Optional[bool]]] = None,
    unseen_faces: Optional[str] = None,
) -> Subdivision:
    """Refine ``mesh`` until no face is visible (Eq. 20) or ``max_faces`` is reached (the most visible
    faces first), in at most ``max_rounds`` rounds. Faces at most ``min_pixels`` across on screen are
    not refined (0: Eq. 20 alone, which near the terminator may refine until the budget). ``unseen_faces``:
    "ignore" (None: the C++ default) the faces the camera sees from behind or edge-on, which are then not
    refined, or "count" them. ``progress(round, faces)`` after each round;
    returning False raises jndmesh.Cancelled."""
    # Integers are checked here against the C++ types too (10**20 faces gave pybind11's "incompatible
    # function arguments"); a budget beyond 2**62 faces is no budget at all.
    mesh = as_mesh(mesh)
    if max_faces is not None and (isinstance(max_faces, bool) or not isinstance(max_faces, (int, np.integer))
                                  or not 1 <= max_faces <= 2**62):
        raise _core.InputError(f"max_faces must be an integer in [1, 2**62], got {max_faces!r}")
    if isinstance(max_rounds, bool) or not isinstance(max_rounds, (int, np.integer)) or not 0 <= max_rounds <= 2**31 - 1:
        raise _core.InputError(f"max_rounds must be an integer in [0, 2**31 - 1], got {max_rounds!r}")
    extra = {} if unseen_faces is None else {"unseen_faces": unseen_faces}
    if unseen_faces is not None and not isinstance(unseen_faces, str):
        raise _core.InputError(f"unseen_faces must be 'count' or 'ignore', got {unseen_faces!r}")
    # A contour width below a thousandth of a pixel refines without a visible stop (1e-320 made 7.8
    # million faces of a 5,856-face mesh); min_pixels = 0 is the paper's criterion without the pixel stop.
    alpha = real("alpha", alpha, 0.0, 1.0)
    contour_pixels = real("contour_pixels", contour_pixels, 1e-3, 1e6)
    min_pixels = real("min_pixels", min_pixels, 0.0, 1e6)
    warn_if_inward(mesh, "adaptive_subdivide")  # the scene's light, and the camera-facing test
    d = _core.adaptive_subdivide(mesh, as_scene_dict(scene), criterion, int(max_faces or 0), int(max_rounds),
                                 alpha, contour_pixels, min_pixels, progress, **extra)
    return Subdivision(mesh=_core.Mesh(d["vertices"], d["faces"]), normals=d["normals"],
                       faces_per_round=list(d["faces_per_round"]), rounds=d["rounds"],
                       budget_reached=d["budget_reached"], selected_faces=d["selected_faces"],
                       visible_faces=d["visible_faces"], seconds=d["seconds"])


def normalized_contrast(mesh: MeshLike, scene: SceneLike = None, reference: Optional[_core.Mesh] = None,
                        normals: Optional[np.ndarray] = None) -> np.ndarray:
    """Per-face ``c · csf(f, l)`` (Eq. 20's criterion) with the camera and luminance fitted to ``reference``
    (default: the mesh itself), shaded with ``normals`` (default: the mesh's area-weighted normals). For a
    refined mesh, pass the original as reference and ``Subdivision.normals``."""
    mesh = as_mesh(mesh)
    if reference is not None and not isinstance(reference, _core.Mesh):
        raise _core.InputError(f"reference must be a jndmesh.Mesh, got {type(reference).__name__}")
    if normals is not None:
        normals = np.asarray(normals, dtype=np.float64)
        if normals.shape != (mesh.n_vertices, 3) or not np.all(np.isfinite(normals)):
            raise _core.InputError(f"normals must be a finite ({mesh.n_vertices}, 3) array (NaN normals gave zeros)")
    return _core.normalized_contrast(np.asarray(mesh.vertices), np.asarray(mesh.faces), as_scene_dict(scene),
                                     reference if reference is not None else mesh, normals)
