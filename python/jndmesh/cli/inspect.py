"""Commands that look at a mesh and the model: info, analyze, csf."""

from __future__ import annotations

import json

import numpy as np

from .. import InputError, num_threads
from ..model import analyze
from .context import CommandContext, add_common, save_npz, summary


def run_info(ctx: CommandContext) -> int:
    args = ctx.args
    path, mesh = ctx.path, ctx.mesh
    stats = mesh.statistics()
    lo, hi = mesh.bounds
    info = {
        "mesh": str(path),
        **stats,
        "bounds_min": lo.tolist(),
        "bounds_max": hi.tolist(),
        "diagonal": mesh.diagonal,
        "closed": stats["boundary_edges"] == 0,
    }
    if args.json:
        print(json.dumps(info))
        return 0
    rows = [
        ("mesh", str(path)),
        ("vertices", f"{stats['vertices']:,}"),
        ("faces", f"{stats['faces']:,}"),
        ("edges", f"{stats['edges']:,}"),
        ("boundary edges", f"{stats['boundary_edges']:,}"),
        ("unreferenced vertices", f"{stats['unreferenced_vertices']:,}"),
        ("zero-area faces", f"{stats['zero_area_faces']:,}"),
        ("Euler characteristic", str(stats["euler_characteristic"])),
        ("bounding box", f"[{lo[0]:.6g}, {lo[1]:.6g}, {lo[2]:.6g}] .. [{hi[0]:.6g}, {hi[1]:.6g}, {hi[2]:.6g}]"),
        ("diagonal", f"{mesh.diagonal:.6g}"),
        ("surface area", f"{stats['surface_area']:.6g}"),
        ("edge length min/mean/max",
         f"{stats['min_edge_length']:.4g} / {stats['mean_edge_length']:.4g} / {stats['max_edge_length']:.4g}"),
        ("threads", str(num_threads())),
    ]
    width = max(len(k) for k, _ in rows)
    for k, v in rows:
        print(f"{k:<{width}}  {v}")
    return 0


def _field(result, name: str):
    """An analysis' array by its output name ("threshold": the contrast threshold)."""
    return getattr(result, "contrast_threshold" if name == "threshold" else name)


def run_analyze(ctx: CommandContext) -> int:
    args = ctx.args
    path, mesh = ctx.path, ctx.mesh
    scene = ctx.scene
    result = analyze(mesh, scene)
    per_face = getattr(result, "regularity", None) is not None
    fields = ["contrast", "frequency", "normalized_contrast", "threshold"] + (["regularity"] if per_face else [])
    info = {
        "mesh": str(path),
        "elements": "faces" if per_face else "edges",
        "count": len(result),
        "global_luminance": result.global_luminance,
        "seconds": result.seconds,
        "visible": int(np.count_nonzero(np.asarray(result.normalized_contrast) > 1.0)),
        **{name: summary(_field(result, name)) for name in fields},
    }
    if per_face:
        info["degenerate"] = result.n_degenerate
    arrays = {name: np.asarray(_field(result, name)) for name in fields}
    if args.npz:
        save_npz(args.npz, **arrays)
        info["npz"] = args.npz
    if args.ply:
        if not per_face:
            raise InputError("analyze --ply: flat shading is analyzed per edge; use --npz")
        from ..ply import write_ply

        order = ["normalized_contrast"] + [n for n in fields if n != "normalized_contrast"]
        write_ply(args.ply, mesh.vertices, mesh.faces, face_properties={n: arrays[n] for n in order})
        info["ply"] = args.ply
    if args.json:
        print(json.dumps(info))
        return 0
    print(f"{path}: {info['count']:,} {info['elements']}, global luminance {result.global_luminance:.4g} cd/m², "
          f"{result.seconds * 1e3:.1f} ms")
    print(f"{info['visible']:,} {info['elements']} with visible contrast (c · csf > 1)")
    print(f"{'':<20}{'mean':>11}{'median':>11}{'p95':>11}{'max':>11}")
    for name in fields:
        st = info[name]
        if st["count"] == 0:
            print(f"{name:<20}{'-':>11}")
            continue
        print(f"{name:<20}{st['mean']:>11.4g}{st['median']:>11.4g}{st['p95']:>11.4g}{st['max']:>11.4g}")
    return 0


def run_csf(ctx: CommandContext) -> int:
    args = ctx.args
    from ..model import csf_peak
    from ..plots import plot_csf, plot_masking

    scene = ctx.scene
    out = args.out or "csf.png"
    plot_csf(scene, path=out)
    files = [out]
    if args.masking:
        plot_masking(scene, path=args.masking)
        files.append(args.masking)
    lum = scene.display.peak_luminance * scene.light.energy
    f, S = csf_peak(lum, scene)
    info = {"png": files, "global_luminance": lum, "peak_frequency": f, "peak_sensitivity": S}
    return ctx.emit(info, [f"CSF at {lum:g} cd/m²: peak {S:.4g} at {f:.3g} cpd; wrote {', '.join(files)}"])


def register(sub) -> None:
    """Add this module's commands and their options to the parser's subcommands."""
    p = sub.add_parser("info", help="print mesh statistics")
    p.add_argument("mesh", nargs="?", help="mesh file (default: the bundled sample mesh)")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.set_defaults(func=run_info)
    p = sub.add_parser("analyze", help="per-face contrast, frequency, regularity and threshold (paper §3-4)")
    add_common(p)
    p.add_argument("--ply", help="write the mesh with the per-face results (and a colour map) to this PLY")
    p.add_argument("--npz", help="write the per-face (per-edge, flat) arrays to this .npz")
    p.set_defaults(func=run_analyze, extras=lambda a: [("pictures", "analyze --ply")] if a.ply else [])
    p = sub.add_parser("csf", help="plot the contrast sensitivity (Eq. 9) and, with --masking, the masking (Eq. 13)")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout and nothing else")
    g = p.add_argument_group("scene")
    g.add_argument("--config", help="scene file (.toml or .json, see jndmesh.Scene.save)")
    g.add_argument("--luminance", type=float, help="display peak luminance, cd/m² (default: the scene's)")
    g.add_argument("--energy", type=float, help="light energy (default: the scene's)")
    p.add_argument("--out", help="CSF plot (default: csf.png)")
    p.add_argument("--masking", help="also plot the masking curves to this PNG")
    p.set_defaults(func=run_csf, extras=lambda a: [("pictures", "jndmesh csf")])
