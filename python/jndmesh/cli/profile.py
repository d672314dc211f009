"""The JND profile and the visibility of a distortion: jnd, visibility (paper §5.1, Eqs. 18-19)."""

from __future__ import annotations

import time

import numpy as np

from .. import Mesh
from ..settings import JndSettings
from .context import CommandContext, add_common, lights_name, save_npz, summary


def run_jnd(ctx: CommandContext) -> int:
    args = ctx.args
    from ..jnd import jnd

    path, mesh = ctx.path, ctx.mesh
    t0 = time.perf_counter()
    settings = ctx.settings(JndSettings())
    r = jnd(mesh, ctx.scene, settings=settings, progress=ctx.progress("jnd"))
    seconds = time.perf_counter() - t0
    t = np.asarray(r.threshold)
    info = {"mesh": str(path), "vertices": mesh.n_vertices, "lights": lights_name(settings), "seconds": seconds,
            "saturated": int(np.count_nonzero(r.saturated)), "threshold": summary(t),
            "threshold_relative": summary(t / mesh.diagonal), "decided_by_dark_face": int(np.count_nonzero(r.decided_by_dark_face))}
    if args.npz:
        save_npz(args.npz, threshold=t, saturated=np.asarray(r.saturated), light_index=np.asarray(r.light_index),
                  deciding_face=np.asarray(r.deciding_face))
        info["npz"] = args.npz
    if args.ply:
        from ..ply import write_ply

        write_ply(args.ply, mesh.vertices, mesh.faces,
                  vertex_properties={"jnd": t, "jnd_relative": t / mesh.diagonal,
                                     "saturated": np.asarray(r.saturated, dtype=np.float64)})
        info["ply"] = args.ply
    st = info["threshold_relative"]
    return ctx.emit(info, [f"{path}: {mesh.n_vertices:,} vertices, {info['lights']} light(s), {seconds:.2f} s",
                              f"JND / D: median {st['median']:.3g}, p5 {st['p5']:.3g}, p95 {st['p95']:.3g}; "
                              f"{info['saturated']:,} saturated"])


def run_visibility(ctx: CommandContext) -> int:
    args = ctx.args
    from ..visibility import visibility

    path, mesh = ctx.path, ctx.mesh
    other = Mesh.load(args.distorted)
    distorted = np.asarray(other.vertices) if (other.n_vertices == mesh.n_vertices and
                                                np.array_equal(other.faces, mesh.faces)) else other
    v = visibility(mesh, distorted, ctx.scene, p=args.p, settings=ctx.settings(JndSettings()), probabilities=False)
    info = {"mesh": str(path), "distorted": args.distorted, "score": v.score, "visible": v.visible,
            "same_connectivity": not isinstance(distorted, Mesh), "theta": summary(v.theta)}
    if args.npz:
        save_npz(args.npz, theta=v.theta, threshold=v.threshold, displaced=v.displaced)
        info["npz"] = args.npz
    if args.ply:
        from ..ply import write_ply

        write_ply(args.ply, mesh.vertices, mesh.faces, vertex_properties={"theta": v.theta, "jnd": v.threshold})
        info["ply"] = args.ply
    return ctx.emit(info, [f"S = {v.score:.4g} ({'visible' if v.visible else 'invisible'}); "
                              f"theta median {info['theta'].get('median', 0):.3g}, max {info['theta'].get('max', 0):.3g}"])


def register(sub) -> None:
    """Add this module's commands and their options to the parser's subcommands."""
    p = sub.add_parser("jnd", help="per-vertex JND profile (paper §5.1)")
    add_common(p, model=True)
    p.add_argument("--npz", help="write threshold, saturated, light_index, deciding_face to this .npz")
    p.add_argument("--ply", help="write the mesh with per-vertex jnd (and a colour map) to this PLY")
    p.set_defaults(func=run_jnd, extras=lambda a: [("pictures", "jnd --ply")] if a.ply else [])
    p = sub.add_parser("visibility", help="visibility score S of a distorted mesh against the reference (Eqs. 18-19)")
    add_common(p, model=True)
    p.add_argument("distorted", help="the distorted mesh (same connectivity, or any: closest points)")
    p.add_argument("--p", type=float, default=2.0, help="Minkowski exponent (default 2)")
    p.add_argument("--npz", help="write theta, threshold, displaced to this .npz")
    p.add_argument("--ply", help="write the reference mesh with per-vertex theta (and a colour map) to this PLY")
    p.set_defaults(func=run_visibility, extras=lambda a: [("pictures", "visibility --ply")] if a.ply else [])
