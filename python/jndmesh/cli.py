"""Command line: ``jndmesh`` (console script) and ``python -m jndmesh``.

Every command runs without arguments on the bundled sample mesh. Errors go to stderr with exit
status 1 (2 for usage errors), without a traceback unless ``--debug`` is given.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from . import Error, Mesh, __version__, num_threads
from .data import sample_mesh_path
from .model import analyze
from .scene import Scene


def _load(path: str | None) -> tuple[Path, Mesh]:
    p = Path(path) if path else sample_mesh_path()
    return p, Mesh.load(p)


def cmd_info(args: argparse.Namespace) -> int:
    path, mesh = _load(args.mesh)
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


def _summary(values: np.ndarray) -> dict:
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return {"count": 0}
    q = np.percentile(v, [5, 50, 95])
    return {"count": int(v.size), "mean": float(v.mean()), "p5": float(q[0]), "median": float(q[1]), "p95": float(q[2]),
            "max": float(v.max())}


def cmd_analyze(args: argparse.Namespace) -> int:
    path, mesh = _load(args.mesh)
    scene = Scene.load(args.config) if args.config else Scene()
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
        **{name: _summary(getattr(result, name)) for name in fields},
    }
    if per_face:
        info["degenerate"] = result.n_degenerate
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


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="jndmesh", description="Visibility of geometric changes on 3D meshes.")
    parser.add_argument("--version", action="version", version=f"jndmesh {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("info", help="print mesh statistics")
    p.add_argument("mesh", nargs="?", help="mesh file (default: the bundled sample mesh)")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.set_defaults(func=cmd_info)
    p = sub.add_parser("analyze", help="per-face contrast, frequency, regularity and threshold (paper §3-4)")
    p.add_argument("mesh", nargs="?", help="mesh file (default: the bundled sample mesh)")
    p.add_argument("--config", help="scene file (.toml or .json, see jndmesh.Scene.save)")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.set_defaults(func=cmd_analyze)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (Error, OSError) as exc:
        if args.debug:
            raise
        print(f"jndmesh {args.command}: error: {exc}", file=sys.stderr)
        return 1
