"""Which way a mesh's faces point, and the same mesh with them turned outwards.

The fixed-light model reads the winding twice: the shading n · L of Eq. 1 (MODEL_NOTES §1) and the
camera-facing test that ``unseen_faces="ignore"`` applies. A mesh wound inwards (the Stanford
``bun_zipper`` scan and the Cyberware horse are) is, to the model, the inside of its far half lit from
behind: its quantization level and subdivision describe a surface nobody sees. Mesh files keep their
winding as given (jndmesh never reorders a user's faces), so the applications that depend on it warn
(:class:`InwardFacesWarning`) and :func:`orient_outward` fixes it. The light-independent JND does not need
it: its light sets are odd in the normal (``GrazingBandLights``), so a reversed winding gives the same
thresholds.

The test is the sign of the enclosed volume, taken about the vertices' centroid so that it does not depend
on where the mesh sits: Σ_f (a − c) · ((b − c) × (d − c)) / 6 over faces (a, b, d). For a closed mesh it
is the volume, negative when the faces point in; for an open one (a scan with holes) it is the volume of
the cone from the centroid, whose sign still says which way most of the surface faces."""

from __future__ import annotations

import contextlib
import contextvars
import warnings

import numpy as np

from . import _core
from .extras import require
from .meshlike import MeshLike, as_mesh


class InwardFacesWarning(UserWarning):
    """A mesh's faces point into the volume they bound, so a fixed light and the camera see its inside."""


def signed_volume(mesh: MeshLike) -> float:
    """The volume the faces enclose, about the vertices' centroid (negative: they point inwards)."""
    mesh = as_mesh(mesh)
    V = np.asarray(mesh.vertices, dtype=np.float64)
    F = np.asarray(mesh.faces)
    if F.shape[0] == 0:
        return 0.0
    c = V.mean(axis=0)
    a, b, d = V[F[:, 0]] - c, V[F[:, 1]] - c, V[F[:, 2]] - c
    return float(np.einsum("ij,ij->i", a, np.cross(b, d)).sum() / 6.0)


def points_inward(mesh: MeshLike) -> bool:
    """Whether the faces point into the volume they bound (:func:`signed_volume` < 0)."""
    return signed_volume(mesh) < 0.0


def orient_outward(mesh: MeshLike) -> _core.Mesh:
    """``mesh`` with each connected component's faces pointing out of it (libigl's ``bfs_orient`` and
    ``orient_outward``: consistent within a component, then away from its centroid by ray casting); the
    same object when nothing is flipped. Vertices and face order are kept; a flipped face keeps its first
    corner. Needs the ``geometry`` extra (libigl)."""
    mesh = as_mesh(mesh)
    require("geometry", "orient_outward")
    import igl

    V = np.asarray(mesh.vertices, dtype=np.float64)
    F = np.asarray(mesh.faces, dtype=np.int64)
    if F.shape[0] == 0:
        return mesh
    consistent, components = igl.bfs_orient(F)
    oriented, _ = igl.orient_outward(V, consistent, np.asarray(components, dtype=np.int64).reshape(-1, 1))
    oriented = np.asarray(oriented)
    if np.array_equal(oriented, F):
        return mesh
    # libigl may write a face rotated as well as reversed; a face is flipped where its output is no
    # rotation of the input. Write it (a, d, b): the same face and first corner, only the winding changed.
    flipped = ~np.any([(np.roll(oriented, k, axis=1) == F).all(axis=1) for k in range(3)], axis=0)
    out = np.array(mesh.faces)  # in the mesh's own index type
    out[flipped] = out[flipped][:, [0, 2, 1]]
    return _core.Mesh(np.asarray(mesh.vertices), out)


def reads_winding(settings) -> bool:
    """Whether a JND under ``settings`` depends on the winding: the scene's own light (``lights=None``),
    or the faces the camera does not see ignored."""
    return settings.lights is None or settings.unseen_faces == "ignore"


# Set while an application that has already checked its mesh runs the others (encode_draco runs
# select_quantization and visibility): they then stay quiet, so one call gives one warning, naming the call
# the user made. A context variable, so that threads (batch on Dask) do not silence each other.
_CHECKED = contextvars.ContextVar("jndmesh_inward_checked", default=False)


@contextlib.contextmanager
def inward_checked():
    """Within this block, :func:`warn_if_inward` stays quiet (the caller has warned already)."""
    token = _CHECKED.set(True)
    try:
        yield
    finally:
        _CHECKED.reset(token)


def warn_if_inward(mesh: _core.Mesh, what: str, settings=None, stacklevel: int = 3) -> None:
    """Warn (:class:`InwardFacesWarning`) when ``mesh`` points inwards, naming the call ``what``; not when
    the JND ``settings`` read no winding (:func:`reads_winding`; None: the call always reads it), nor inside
    :func:`inward_checked`."""
    if _CHECKED.get() or (settings is not None and not reads_winding(settings)):
        return
    volume = signed_volume(mesh)
    if volume < 0.0:
        warnings.warn(f"{what}: the mesh's faces point inwards (signed volume {volume:.4g}), so the scene's "
                      "light and camera see its inside; jndmesh.orient_outward(mesh) (the CLI's --orient-outward) "
                      "turns them outwards", InwardFacesWarning, stacklevel=stacklevel)


__all__ = ["InwardFacesWarning", "inward_checked", "orient_outward", "points_inward", "reads_winding", "signed_volume",
           "warn_if_inward"]
