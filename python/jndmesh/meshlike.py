"""The meshes every entry point accepts (``MeshLike``), and the one conversion they all use: a
jndmesh.Mesh as it is; a ``(vertices, faces)`` pair; a mesh object of another library (trimesh's
``vertices``/``faces``, Open3D's ``vertices``/``triangles``, meshio's ``points`` and triangle cells,
pymeshlab's ``vertex_matrix()``/``face_matrix()``); or a path, loaded with :meth:`Mesh.load` (glTF and
GLB with :func:`jndmesh.gltf.read_gltf`: the scene's triangles in world space).

The arrays are copied into the C++ mesh once, and the checks are :class:`Mesh`'s own (shapes, dtypes,
indices, finite coordinates). Its ``vertices`` and ``faces`` are read-only views: give other libraries
``np.array(mesh.vertices)`` where they need a writable copy (Open3D's ``Vector3dVector``, trimesh edits in
place)."""

from __future__ import annotations

import os
from typing import Any, Union

import numpy as np

from . import _core

#: A jndmesh.Mesh, a (vertices, faces) pair, a trimesh / Open3D / meshio / pymeshlab mesh, or a path.
MeshLike = Union[_core.Mesh, tuple, Any, str, os.PathLike]


class NotAMesh(_core.InputError, TypeError):
    """What was given where a mesh is expected is none of MeshLike's kinds (an InputError and a TypeError)."""


def _is_pair(obj) -> bool:
    """A (vertices, faces) pair: two array-likes, neither a mesh nor a path."""
    return (isinstance(obj, (tuple, list)) and len(obj) == 2 and
            not any(isinstance(x, (_core.Mesh, str, os.PathLike)) or _arrays(x) is not None for x in obj))


def _arrays(obj):
    """(vertices, faces) of a mesh object of another library, or None."""
    if hasattr(obj, "vertex_matrix") and hasattr(obj, "face_matrix"):  # pymeshlab.Mesh
        return obj.vertex_matrix(), obj.face_matrix()
    if hasattr(obj, "points") and hasattr(obj, "cells_dict"):  # meshio.Mesh
        cells = obj.cells_dict
        if set(cells) - {"triangle"}:
            raise _core.InputError(f"a meshio mesh must hold triangles only, got cells {sorted(cells)}")
        return obj.points, cells.get("triangle", np.zeros((0, 3), dtype=np.int64))
    if hasattr(obj, "vertices") and hasattr(obj, "faces"):  # trimesh.Trimesh, and others alike
        return obj.vertices, obj.faces
    if hasattr(obj, "vertices") and hasattr(obj, "triangles"):  # open3d.geometry.TriangleMesh (after trimesh,
        return np.asarray(obj.vertices), np.asarray(obj.triangles)  # whose `triangles` are corner positions)
    return None


def as_mesh(obj: MeshLike, what: str = "mesh") -> _core.Mesh:
    """``obj`` as a jndmesh.Mesh (see the module's text), or InputError saying what was given."""
    if isinstance(obj, _core.Mesh):
        return obj
    if isinstance(obj, (str, os.PathLike)):
        from .gltf import is_gltf, read_gltf

        return read_gltf(obj) if is_gltf(obj) else _core.Mesh.load(obj)
    if _is_pair(obj):
        return _core.Mesh(np.asarray(obj[0]), np.asarray(obj[1]))
    arrays = _arrays(obj)
    if arrays is not None:
        V, F = arrays
        return _core.Mesh(np.asarray(V), np.asarray(F))
    raise NotAMesh(f"{what} must be a jndmesh.Mesh, a (vertices, faces) pair, a trimesh, Open3D, meshio "
                   f"or pymeshlab mesh, or a path, got {type(obj).__name__}")


def is_mesh_like(obj) -> bool:
    """Whether ``obj`` is a mesh (not an array of positions): what visibility's second argument may be."""
    return isinstance(obj, (_core.Mesh, str, os.PathLike)) or _arrays(obj) is not None or (
        isinstance(obj, tuple) and _is_pair(obj))


__all__ = ["MeshLike", "NotAMesh", "as_mesh", "is_mesh_like"]
