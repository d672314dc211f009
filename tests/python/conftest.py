"""Shared fixtures of the jndmesh Python test suite.

Real meshes
-----------
Most geometric tests run on real scanned meshes kept outside the repository, in the folder named by
the environment variable ``JNDMESH_MESHES`` (default: ``<repo>/../shared/meshes``). When that folder
(or a mesh in it) is missing, the tests that need it are skipped, except under CI (``CI`` set to
anything but ``""``, ``0`` or ``false``), where they fail: CI must never silently skip them.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

import jndmesh

REPO = Path(__file__).resolve().parents[2]


def meshes_dir() -> Path:
    """Folder holding the shared real meshes."""
    return Path(os.environ.get("JNDMESH_MESHES", REPO.parent / "shared" / "meshes"))


def running_in_ci() -> bool:
    return os.environ.get("CI", "").strip().lower() not in ("", "0", "false", "no")


def _unavailable(reason: str) -> None:
    if running_in_ci():
        pytest.fail(f"{reason} (CI is set: tests on real meshes must not be skipped)", pytrace=False)
    pytest.skip(reason)


SAMPLE = "sample"  # name standing for the bundled sample mesh (needs no shared folder)


def real_mesh_path(name: str) -> Path:
    """Path of a shared real mesh; skips the test (fails it under CI) when it is not there.
    ``SAMPLE`` gives the bundled sample mesh."""
    if name == SAMPLE:
        return jndmesh.data.sample_mesh_path()
    folder = meshes_dir()
    if not folder.is_dir():
        _unavailable(f"real-mesh folder {folder} not found (set JNDMESH_MESHES)")
    path = folder / name
    if not path.is_file():
        _unavailable(f"real mesh {path} not found")
    return path


_loaded: dict[str, jndmesh.Mesh] = {}


def load_real_mesh(name: str) -> jndmesh.Mesh:
    """A shared real mesh, loaded once per session (meshes are immutable, so sharing is safe)."""
    if name not in _loaded:
        _loaded[name] = jndmesh.Mesh.load(real_mesh_path(name))
    return _loaded[name]


@pytest.fixture(scope="session")
def real_mesh():
    """Factory fixture: ``real_mesh("bunny_3301.ply")`` -> jndmesh.Mesh (skips/fails when missing);
    ``real_mesh("sample")`` is the bundled sample mesh."""
    return load_real_mesh


@pytest.fixture(scope="session")
def real_path():
    """Factory fixture: ``real_path("bunny_3301.ply")`` -> Path (skips/fails when missing)."""
    return real_mesh_path


@pytest.fixture(scope="session")
def sample_mesh() -> jndmesh.Mesh:
    """The bundled sample mesh (spot_2930.ply)."""
    return jndmesh.data.sample_mesh()


@pytest.fixture
def tetrahedron():
    """A closed, consistently (outward) oriented unit right tetrahedron: (vertices, faces)."""
    V = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]], dtype=np.int32)
    return V, F


@pytest.fixture
def restore_threads():
    """Puts jndmesh's thread count back to OpenMP's default after the test."""
    yield
    jndmesh.set_num_threads(0)
