"""Pictures of a mesh as the model sees it (``render.hpp``): the scene's camera and light,
Phong-interpolated normals and Lambert shading, on the display's pixel grid; or a colour map of any
per-vertex or per-face array, shaded, with a colour bar. PNG files are written with Pillow, atomically.

Grey levels are the displayed luminance L = black + l Y (MODEL_NOTES §1; the black as Display.black_scaling
shows it) over the display's peak, encoded with the sRGB-like gamma 1/2.2 that a monitor undoes.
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
              normals: Optional[np.ndarray] = None, frame: bool = False) -> dict:
    """The raw rendering from the scene's camera: ``shading`` (H, W) Y in [0, 1] (NaN: background), ``face``
    (H, W) (-1: background), ``barycentric`` (H, W, 3), ``seconds``. ``frame``: the field of view narrowed so
    that the mesh fills the image (the camera's position and direction kept; the model's own view, its
    pixel sizes, is the unframed one)."""
    # Checked here: a negative size rendered at the display's silently, 1e30 gave pybind11's TypeError.
    mesh = as_mesh(mesh)
    w = 0 if width is None else integer("width", width, 1, 2**31 - 1)  # the core checks the image size
    h = 0 if height is None else integer("height", height, 1, 2**31 - 1)
    return _core.render(mesh, as_scene_dict(scene), w, h, None if normals is None else _normals(mesh, normals),
                        bool(frame))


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


#: The pictures' background: a neutral mid grey (lit white and unlit black surfaces both stand out).
BACKGROUND = (128, 128, 128)


def _with_colorbar(img, cmap, lo: float, hi: float, label: str, bg):
    """``img`` with a vertical colour bar on its right: the ramp from ``lo`` (bottom) to ``hi`` (top), five
    ticks with their values, and ``label`` as its title."""
    from PIL import Image, ImageDraw, ImageFont

    size = max(11, img.height // 40)
    font = ImageFont.load_default(size=size)
    bar_w, pad = max(14, img.width // 50), max(8, img.height // 60)
    labels = [f"{lo + (hi - lo) * k / 4:.3g}" for k in range(5)]
    text_w = max(int(font.getlength(t)) for t in labels + [label or ""])
    canvas = Image.new("RGB", (img.width + 3 * pad + bar_w + text_w + pad, img.height), tuple(int(c) for c in bg))
    canvas.paste(img, (0, 0))
    top, h = 3 * pad + size, img.height - 6 * pad - size
    ramp = cmap(np.linspace(1, 0, h))[:, :3]
    strip = Image.fromarray((255 * np.repeat(ramp[:, None, :], bar_w, axis=1)).astype(np.uint8), "RGB")
    x0 = img.width + pad
    canvas.paste(strip, (x0, top))
    draw = ImageDraw.Draw(canvas)
    draw.rectangle([x0 - 1, top - 1, x0 + bar_w, top + h], outline="black")
    for k, text in enumerate(labels):
        y = top + h - 1 - round(k * (h - 1) / 4)
        draw.line([x0 + bar_w, y, x0 + bar_w + pad // 2, y], fill="black")
        draw.text((x0 + bar_w + pad, y - size // 2), text, fill="black", font=font)
    if label:
        draw.text((x0, pad), label, fill="black", font=font)
    return canvas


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
    frame: bool = True,
    background=BACKGROUND,
):
    """A PIL image of ``mesh`` from the scene's camera, framed (``frame``: the mesh fills the picture) on a
    neutral ``background``: its shading, or ``values`` (one per vertex, interpolated, or one per face)
    through ``colormap`` over [vmin, vmax] (default: the 2nd and 98th percentiles), modulated by the shading,
    with a colour bar titled ``label``, with ticks. Saved as PNG to ``path`` when given."""
    mesh = as_mesh(mesh)
    require("pictures", "render")
    from PIL import Image

    vmin = None if vmin is None else real("vmin", vmin)
    vmax = None if vmax is None else real("vmax", vmax)
    if vmin is not None and vmax is not None and not vmin < vmax:
        raise _core.InputError(f"vmin must be below vmax, got {vmin!r} and {vmax!r}")
    cmap = _colormap(colormap) if values is not None else None
    sc = scene if isinstance(scene, Scene) else (Scene.from_dict(scene) if isinstance(scene, dict) else Scene())
    r = rasterize(mesh, sc, width, height, normals, frame=frame)
    bg = np.asarray(background, dtype=np.float64).reshape(-1)[:3] * np.ones(3)
    Y, face, bc = r["shading"], r["face"], r["barycentric"]
    seen = face >= 0
    levels = _core.scene_luminance(mesh, sc.to_dict())  # the analysis's E (a point light's falloff, the cap)
    lum, black = levels["global_luminance"], levels["black_luminance"]
    L = np.where(seen, black + lum * np.nan_to_num(Y), black)
    grey = np.clip(L / sc.display.peak_luminance, 0, 1) ** (1 / 2.2)
    if values is None:
        rgb = np.where(seen[..., None], np.repeat((255 * grey)[..., None], 3, axis=2), bg)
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
        rgb = np.where(seen[..., None], 255 * colour * shade, bg)
        rgb = np.where((seen & ~np.isfinite(pv))[..., None], 160.0, rgb)  # undefined values: grey
    img = Image.fromarray(np.clip(rgb, 0, 255).astype(np.uint8), "RGB")
    if values is not None and colorbar:
        img = _with_colorbar(img, cmap, lo, hi, label, bg)
    if path is not None:
        atomic_write(path, lambda tmp: img.save(tmp, format="PNG"))
    return img
