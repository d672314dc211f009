"""Pictures: render (the mesh as the model sees it, or a map of a result)."""

from __future__ import annotations

import numpy as np

from ..model import analyze
from ..settings import JndSettings
from .context import CommandContext, add_common


RENDER_VALUES = ("shading", "jnd", "contrast", "normalized_contrast", "regularity", "threshold", "frequency")


def run_render(ctx: CommandContext) -> int:
    args = ctx.args
    from ..render import _colormap, render

    if args.values != "shading":
        _colormap(args.colormap)  # before the work: an unknown name raised KeyError after the JND
    path, mesh = ctx.path, ctx.mesh
    scene = ctx.scene
    values, label = None, args.values
    if args.values == "jnd":
        from ..jnd import jnd

        values = np.asarray(jnd(mesh, scene, settings=ctx.settings(JndSettings()),
                                progress=ctx.progress("jnd")).threshold) / mesh.diagonal
        label = "JND / D"
    elif args.values != "shading":
        values = np.asarray(getattr(analyze(mesh, scene), "contrast_threshold" if args.values == "threshold" else args.values))
        if args.values in ("normalized_contrast", "threshold", "contrast"):
            values = np.log10(np.where(values > 0, values, np.nan))
            label = f"log10 {args.values}"
    out = args.out or f"{path.stem}_{args.values}.png"
    img = render(mesh, scene, values=values, colormap=args.colormap, path=out, width=args.width, height=args.height,
                 label=label)
    info = {"mesh": str(path), "png": out, "values": args.values, "width": img.width, "height": img.height}
    return ctx.emit(info, [f"{out}: {img.width} x {img.height}, {args.values}"])


def register(sub) -> None:
    """Add this module's commands and their options to the parser's subcommands."""
    p = sub.add_parser("render", help="PNG of the mesh as the model sees it, or a map of a per-face/vertex result")
    add_common(p, model=True)
    p.add_argument("--values", choices=RENDER_VALUES, default="shading",
                   help="what to show: the shading the model sees, or a per-vertex/face result as a colour map")
    p.add_argument("--colormap", default="viridis", help="matplotlib colour map of --values")
    p.add_argument("--width", type=int, help="image width in pixels (default: the scene's viewport)")
    p.add_argument("--height", type=int, help="image height in pixels (default: the scene's viewport)")
    p.add_argument("--out", help="PNG path (default: MESH_VALUES.png)")
    p.set_defaults(func=run_render, extras=lambda a: [("pictures", "jndmesh render")])
