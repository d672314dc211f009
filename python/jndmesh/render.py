"""Pictures of a mesh as the model sees it (``render.hpp``): the scene's camera and light,
Phong-interpolated normals and Lambert shading, on the display's pixel grid; or a colour map of any
per-vertex or per-face array, shaded, with a colour bar. PNG files are written with Pillow, atomically.

Grey levels are the displayed luminance L = L_black + l Y (MODEL_NOTES §1) over the display's peak,
encoded with the sRGB-like gamma 1/2.2 that a monitor undoes.
"""

from __future__ import annotations

import os
from typing import Optional, Union

import numpy as np

from . import _core
from .meshlike import MeshLike, as_mesh
from .extras import require
from ._checks import integer, real
from ._files import atomic_write
from .scene import SceneLike
from .scene import Scene, as_scene_dict


def rasterize(mesh: MeshLike, scene: SceneLike = None, width: Optional[int] = None, height: Optional[int] = None,
              normals: Optional[np.ndarray] = None) -> dict:
    """The raw rendering: ``shading`` (H, W) Y in [0, 1] (NaN: background), ``face`` (H, W) (-1: background),
    ``barycentric`` (H, W, 3), ``seconds``."""
    # Checked here: a negative size rendered at the display's silently, 1e30 gave pybind11's TypeError.
    mesh = as_mesh(mesh)
    w = 0 if width is None else integer("width", width, 1, 2**31 - 1)  # the core checks the image size
    h = 0 if height is None else integer("height", height, 1, 2**31 - 1)
    return _core.render(mesh, as_scene_dict(scene), w, h, None if normals is None else _normals(mesh, normals))


def _normals(mesh: MeshLike, normals) -> np.ndarray:
    """Per-vertex shading normals, (N, 3) finite, or InputError."""
    n = np.asarray(normals, dtype=np.float64)
    if n.shape != (mesh.n_vertices, 3) or not np.all(np.isfinite(n)):
        raise _core.InputError(f"normals must be a finite ({mesh.n_vertices}, 3) array, got shape {n.shape}")
    return n


def _colormap(name: str):
    """matplotlib's colormap ``name``, or InputError naming the choices (checked before any work)."""
    require("pictures", "value maps (colormap)")
    from matplotlib import colormaps

    if not isinstance(name, str) or name not in colormaps:
        some = ", ".join(sorted(c for c in colormaps if not c.endswith("_r"))[:12])
        raise _core.InputError(f"unknown colormap {name!r} (matplotlib's, e.g. {some}, ...)")
    return colormaps[name]


def render(
    mesh: MeshLike,
    scene: SceneLike = None,
    values: Optional[np.ndarray] = None,
    colormap: str = "viridis",
    path: Optional[Union[str, os.PathLike]] = None,
    width: Optional[int] = None,
    height: Optional[int] = None,
    normals: Optional[np.ndarray] = None,
    vmin: Optional[float] = None,
    vmax: Optional[float] = None,
    colorbar: bool = True,
    label: str = "",
):
    """A PIL image of ``mesh`` under ``scene``: its shading, or ``values`` (one per vertex, interpolated,
    or one per face) through ``colormap`` over [vmin, vmax] (default: the 2nd and 98th percentiles),
    modulated by the shading, with a colour bar. Saved as PNG to ``path`` when given."""
    mesh = as_mesh(mesh)
    require("pictures", "render")
    from PIL import Image, ImageDraw

    vmin = None if vmin is None else real("vmin", vmin)
    vmax = None if vmax is None else real("vmax", vmax)
    if vmin is not None and vmax is not None and not vmin < vmax:
        raise _core.InputError(f"vmin must be below vmax, got {vmin!r} and {vmax!r}")
    cmap = _colormap(colormap) if values is not None else None
    sc = scene if isinstance(scene, Scene) else (Scene.from_dict(scene) if isinstance(scene, dict) else Scene())
    r = rasterize(mesh, sc, width, height, normals)
    Y, face, bc = r["shading"], r["face"], r["barycentric"]
    seen = face >= 0
    lum = sc.display.peak_luminance * sc.light.energy
    L = np.where(seen, sc.display.black_luminance + lum * np.nan_to_num(Y), sc.display.black_luminance)
    grey = np.clip(L / sc.display.peak_luminance, 0, 1) ** (1 / 2.2)
    if values is None:
        rgb = np.repeat((255 * np.where(seen, grey, 1.0))[..., None], 3, axis=2)
    else:
        v = np.asarray(values, dtype=np.float64).ravel()
        if v.shape[0] == mesh.n_vertices:
            corners = np.asarray(mesh.faces)[np.where(seen, face, 0)]
            pv = np.einsum("hwk,hwk->hw", v[corners], bc)
        elif v.shape[0] == mesh.n_faces:
            pv = v[np.where(seen, face, 0)]
        else:
            raise _core.InputError(f"values must have one entry per vertex ({mesh.n_vertices}) or face ({mesh.n_faces}), "
                                   f"got {v.shape[0]}")
        finite = seen & np.isfinite(pv)
        lo = vmin if vmin is not None else (float(np.percentile(pv[finite], 2)) if finite.any() else 0.0)
        hi = vmax if vmax is not None else (float(np.percentile(pv[finite], 98)) if finite.any() else 1.0)
        t = np.clip((pv - lo) / (hi - lo if hi > lo else 1.0), 0, 1)
        colour = cmap(np.where(finite, t, 0.0))[..., :3]
        shade = 0.35 + 0.65 * np.nan_to_num(Y)[..., None]  # keep the shape readable under the colours
        rgb = np.where(seen[..., None], 255 * colour * shade, 255.0)
        rgb = np.where((seen & ~np.isfinite(pv))[..., None], 160.0, rgb)  # undefined values: grey
    img = Image.fromarray(np.clip(rgb, 0, 255).astype(np.uint8), "RGB")
    if values is not None and colorbar:
        bar_w, pad = max(12, img.width // 60), max(8, img.width // 100)
        canvas = Image.new("RGB", (img.width + bar_w + 8 * pad, img.height), "white")
        canvas.paste(img, (0, 0))
        h = img.height - 4 * pad
        ramp = cmap(np.linspace(1, 0, h))[:, :3]
        strip = Image.fromarray((255 * np.repeat(ramp[:, None, :], bar_w, axis=1)).astype(np.uint8), "RGB")
        canvas.paste(strip, (img.width + pad, 2 * pad))
        draw = ImageDraw.Draw(canvas)
        draw.text((img.width + 2 * pad + bar_w, 2 * pad), f"{hi:.3g}", fill="black")
        draw.text((img.width + 2 * pad + bar_w, 2 * pad + h - 10), f"{lo:.3g}", fill="black")
        if label:
            draw.text((img.width + pad, pad // 2), label, fill="black")
        img = canvas
    if path is not None:
        atomic_write(path, lambda tmp: img.save(tmp, format="PNG"))
    return img
