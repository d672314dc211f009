"""Data shipped with jndmesh.

``spot_2930.ply``: Spot, by Keenan Crane, released by its author into the public domain
(2,930 vertices, 5,856 faces, closed, genus 0; binary PLY converted from spot_triangulated.obj).
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

SAMPLE_MESH = "spot_2930.ply"


def sample_mesh_path() -> Path:
    """Path of the bundled sample mesh (Spot, public domain, credit Keenan Crane)."""
    path = resources.files(__name__) / SAMPLE_MESH
    return Path(str(path))


def sample_mesh():
    """The bundled sample mesh as a :class:`jndmesh.Mesh`."""
    from .. import Mesh

    return Mesh.load(sample_mesh_path())
