"""Draco encoding at the perceptually optimal quantization level (paper §5.2 with a real encoder).

``encode_draco`` selects the level (`select_quantization`, unless ``bits`` is given), encodes the
positions with DracoPy on exactly that grid (``quantization_origin`` / ``quantization_range`` set to the
grid's cube, ``preserve_order=True`` so vertex i stays vertex i), decodes the file back and measures the
decoded positions with `visibility`. Draco dequantizes in single precision, so the decoded S can differ
from the selection's in the last digits; if that makes it exceed 1, one more bit is used (reported in
``bumped``). The file is written atomically: an error leaves no partial file.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Optional, Union

import numpy as np

from . import _core
from .meshlike import MeshLike, as_mesh
from .extras import require
from ._files import atomic_write
from .orientation import inward_checked, warn_if_inward
from .scene import SceneLike
from .quantization import (DEFAULT_BITS, DEFAULT_SETTINGS, GLTFPACK_MAX_BITS, QuantizationGrid, QuantizationResult,
                           _check_bits, quantization_grid, select_quantization)
from .settings import JndSettings, resolve
from .visibility import visibility


@dataclass(frozen=True)
class DracoResult:
    """``path`` written with ``bits`` per coordinate (``size`` bytes); ``score``: S of the decoded
    positions; ``decoded``: those positions; ``selection``: the level search (None when ``bits`` was
    given); ``bumped``: levels added because the single-precision decoding crossed S = 1."""

    path: Path
    bits: int
    size: int
    score: float
    decoded: np.ndarray
    grid: QuantizationGrid
    selection: Optional[QuantizationResult]
    bumped: int = 0

    @property
    def gltfpack_vp(self) -> Optional[int]:
        """The equivalent gltfpack ``-vp`` (same grid; None above 16 bits)."""
        return self.bits if self.bits <= GLTFPACK_MAX_BITS else None

    @property
    def bits_per_vertex(self) -> float:
        return 8.0 * self.size / len(self.decoded)


def _draco():
    require("draco", "Draco compression")
    import DracoPy

    return DracoPy


def _check_compression_level(level) -> int:
    if isinstance(level, (bool, np.bool_)) or not isinstance(level, (int, np.integer)) or not 0 <= int(level) <= 10:
        raise _core.InputError(f"compression_level must be an integer in [0, 10], got {level!r}")
    return int(level)


def draco_roundtrip(mesh: MeshLike, bits: int, grid: QuantizationGrid, compression_level: int = 7):
    """Encode ``mesh``'s positions with Draco at ``bits`` on ``grid`` and decode them: (bytes, decoded (N, 3)).
    ``bits`` in [1, 30] (Draco's 0 would store the positions unquantized), ``compression_level`` in [0, 10]."""
    mesh = as_mesh(mesh)
    bits = _check_bits(bits)
    compression_level = _check_compression_level(compression_level)
    if not isinstance(grid, QuantizationGrid):
        raise _core.InputError(f"grid must be a jndmesh.QuantizationGrid, got {type(grid).__name__}")
    DracoPy = _draco()
    V = np.asarray(mesh.vertices, dtype=np.float64)
    grid.quantize(V, bits)  # InputError for a grid that does not hold the mesh (Draco clamped it silently)
    F = np.asarray(mesh.faces, dtype=np.uint32)
    data = DracoPy.encode(V, F, quantization_bits=int(bits), compression_level=int(compression_level),
                          quantization_range=float(grid.side), quantization_origin=[float(x) for x in grid.origin],
                          preserve_order=True)
    decoded = DracoPy.decode(data)
    points = np.asarray(decoded.points, dtype=np.float64).reshape(-1, 3)
    faces = np.asarray(decoded.faces, dtype=np.int64).reshape(-1, 3)
    if points.shape != V.shape or not np.array_equal(faces, F.astype(np.int64)):
        raise _core.Error("Draco did not preserve the vertex and face order (preserve_order=True was ignored)")
    return bytes(data), points


def encode_draco(
    mesh: MeshLike,
    path: Union[str, os.PathLike],
    scene: SceneLike = None,
    bits: Optional[int] = None,
    settings: Optional[JndSettings] = None,
    grid: Optional[QuantizationGrid] = None,
    compression_level: int = 7,
    p: float = 2.0,
    levels=DEFAULT_BITS,
    progress=None,
    **conveniences,
) -> DracoResult:
    """Write ``mesh`` as a Draco file at the lowest invisible quantization level (or at ``bits``) and
    check the decoded positions with `visibility` under the same scene and JND ``settings`` (default
    `select_quantization`'s, ``DEFAULT_SETTINGS``; or their fields as keywords)."""
    mesh = as_mesh(mesh)
    require("draco", "encode_draco")  # before the quantization search
    settings = resolve(settings, DEFAULT_SETTINGS, **conveniences)
    path = Path(path)
    compression_level = _check_compression_level(compression_level)
    if bits is not None:
        bits = _check_bits(bits)
    grid = grid or quantization_grid(mesh)
    warn_if_inward(mesh, "encode_draco", settings)
    selection = None
    with inward_checked():  # one warning, above, not one from each call below
        if bits is None:
            selection = select_quantization(mesh, scene, bits=levels, settings=settings, p=p, grid=grid,
                                            progress=progress)
            if selection.bits is None:
                raise _core.Error(f"no quantization level in {min(levels)}..{max(levels)} bits is invisible "
                                  f"(S = {selection.scores[max(levels)]:.3g} at {max(levels)} bits)")
            bits = selection.bits
        bumped = 0
        while True:
            data, decoded = draco_roundtrip(mesh, bits, grid, compression_level)
            score = visibility(mesh, decoded, scene, p=p, settings=settings, probabilities=False,
                               progress=progress).score
            if score <= 1.0 or selection is None or bits >= 30:
                break
            bits, bumped = bits + 1, bumped + 1
    atomic_write(path, lambda tmp: tmp.write_bytes(data))
    return DracoResult(path=path, bits=bits, size=len(data), score=score, decoded=decoded, grid=grid,
                       selection=selection, bumped=bumped)
