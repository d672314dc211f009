"""PLY output that keeps the input geometry and adds scalar properties per vertex and per face, with a
colour map, so that MeshLab shows a map at once: the first vertex (or face) property is also written as
``quality`` and as ``red green blue alpha`` colours. Binary little-endian, written atomically."""

from __future__ import annotations

import re
from typing import Dict, Optional

import numpy as np

from . import _core
from ._files import atomic_write
from .extras import require


def _colours(values: np.ndarray, colormap: str) -> np.ndarray:
    from matplotlib import colormaps  # write_ply required it

    v = np.asarray(values, dtype=np.float64)
    finite = np.isfinite(v)
    lo, hi = (np.percentile(v[finite], [2, 98]) if finite.any() else (0.0, 1.0))
    t = np.clip((v - lo) / (hi - lo if hi > lo else 1.0), 0, 1)
    rgba = (255 * colormaps[colormap](np.where(finite, t, 0.0))).astype(np.uint8)
    rgba[~finite, :3] = 160
    return rgba


def write_ply(path, vertices: np.ndarray, faces: np.ndarray, vertex_properties: Optional[Dict[str, np.ndarray]] = None,
              face_properties: Optional[Dict[str, np.ndarray]] = None, colormap: str = "viridis") -> None:
    """Write ``vertices`` (N, 3, as float64 ``x y z``), ``faces`` (M, 3) and float properties (names of
    letters, digits and underscores; NaN allowed) to ``path``."""
    require("pictures", "PLY output (its colour maps)")
    V = np.asarray(vertices, dtype=np.float64)
    F = np.asarray(faces, dtype=np.int32)
    if V.ndim != 2 or V.shape[1] != 3 or F.ndim != 2 or F.shape[1] != 3:
        raise _core.InputError("write_ply: vertices and faces must be (N, 3) and (M, 3)")
    if F.size and (F.min() < 0 or F.max() >= len(V)):
        raise _core.InputIndexError("write_ply: a face index is outside the vertex array")
    vp, fp = dict(vertex_properties or {}), dict(face_properties or {})
    for kind, props, n in (("vertex", vp, len(V)), ("face", fp, len(F))):
        for name, a in props.items():
            if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name) or name in ("x", "y", "z", "quality", "red", "green",
                                                                               "blue", "alpha", "vertex_indices"):
                raise _core.InputError(f"write_ply: bad {kind} property name {name!r}")
            if np.asarray(a).shape != (n,):
                raise _core.InputError(f"write_ply: {kind} property {name!r} must have {n} values")
    vdt = [("x", "<f8"), ("y", "<f8"), ("z", "<f8")] + [(k, "<f4") for k in vp]
    fdt = [("n", "u1"), ("i", "<i4", (3,))] + [(k, "<f4") for k in fp]
    if vp:
        vdt += [("quality", "<f4"), ("red", "u1"), ("green", "u1"), ("blue", "u1"), ("alpha", "u1")]
    if fp:
        fdt += [("quality", "<f4"), ("red", "u1"), ("green", "u1"), ("blue", "u1"), ("alpha", "u1")]
    va = np.zeros(len(V), dtype=vdt)
    va["x"], va["y"], va["z"] = V.T
    for k, a in vp.items():
        va[k] = a
    fa = np.zeros(len(F), dtype=fdt)
    fa["n"], fa["i"] = 3, F
    for k, a in fp.items():
        fa[k] = a
    for arr, props in ((va, vp), (fa, fp)):
        if props:
            first = np.asarray(next(iter(props.values())), dtype=np.float64)
            arr["quality"] = first
            rgba = _colours(first, colormap)
            for c, name in enumerate(("red", "green", "blue", "alpha")):
                arr[name] = rgba[:, c]
    names = {"<f8": "double", "<f4": "float", "u1": "uchar"}
    header = ["ply", "format binary_little_endian 1.0", "comment written by jndmesh", f"element vertex {len(V)}"]
    header += [f"property {names[d[1]]} {d[0]}" for d in vdt]
    header += [f"element face {len(F)}", "property list uchar int vertex_indices"]
    header += [f"property {names[d[1]]} {d[0]}" for d in fdt[2:]]
    header.append("end_header")

    def write(tmp):
        with open(tmp, "wb") as f:
            f.write(("\n".join(header) + "\n").encode("ascii"))
            f.write(va.tobytes())
            f.write(fa.tobytes())

    atomic_write(path, write)
