"""Command line: ``jndmesh`` (console script) and ``python -m jndmesh``.

Every command runs without arguments on the bundled sample mesh. Errors go to stderr with exit
status 1 (2 for usage errors), without a traceback unless ``--debug`` is given. ``--json`` prints one
JSON object on stdout and nothing else. Output files are written to a temporary name and renamed, so an
interrupted run leaves no partial file.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import re
import sys
import time
from pathlib import Path

import numpy as np

from . import Error, InputError, Mesh, __version__, num_threads
from ._files import atomic_write
from .data import sample_mesh_path
from .lights import GrazingBandLights, HemisphereLights
from .model import analyze
from .scene import Camera, DirectionalLight, Display, PointLight, Scene, Viewer
from .settings import JndSettings


def _load(path: str | None) -> tuple[Path, Mesh]:
    global _INPUT_SUFFIX
    p = Path(path) if path else sample_mesh_path()
    _INPUT_SUFFIX = p.suffix or ".ply"
    return p, Mesh.load(p)


def _scene(args: argparse.Namespace) -> Scene:
    """The scene: --config, then the individual options over it."""
    scene = Scene.load(args.config) if getattr(args, "config", None) else Scene()
    if getattr(args, "distance_cm", None) is not None:
        scene.viewer = Viewer(distance_cm=args.distance_cm)
    display = {}
    if getattr(args, "display", None):
        m = re.fullmatch(r"(\d+)x(\d+)@([0-9.]+)(?:in)?", args.display)
        if not m:
            raise InputError(f"--display must look like 1600x1200@20in, got {args.display!r}")
        display.update(width_px=int(m[1]), height_px=int(m[2]), diagonal_in=float(m[3]))
    if getattr(args, "luminance", None) is not None:
        display["peak_luminance"] = args.luminance
    if display:
        scene.display = dataclasses.replace(scene.display, **display)
    light = scene.light
    if getattr(args, "light", None):
        kind, _, xyz = args.light.partition(":")
        try:
            v = tuple(float(x) for x in xyz.split(","))
        except ValueError:
            v = ()
        if kind not in ("dir", "point") or len(v) != 3:
            raise InputError(f"--light must be dir:x,y,z or point:x,y,z, got {args.light!r}")
        light = DirectionalLight(direction=v, energy=light.energy) if kind == "dir" else PointLight(position=v, energy=light.energy)
    if getattr(args, "energy", None) is not None:
        light = dataclasses.replace(light, energy=args.energy)
    scene.light = light
    if getattr(args, "fov", None) is not None:
        scene.camera = dataclasses.replace(scene.camera, fov_deg=args.fov)
    Scene.from_dict(scene.to_dict())  # validates the combination (C++ rules)
    return scene


def _settings(args: argparse.Namespace, default: JndSettings) -> JndSettings:
    """The JND settings of a command: its application's ``default``, with each option given replacing its
    field (--lights, --n-lights, --tau, --dark-faces, --unseen-faces; an option left out keeps the
    default's value, so no default is retyped here)."""
    lights = default.lights
    kind, n = getattr(args, "lights", None), getattr(args, "n_lights", None)
    if kind == "scene":
        lights = None
    elif kind in ("band", "hemisphere"):
        lights = GrazingBandLights() if kind == "band" else HemisphereLights()
    if n is not None:
        if lights is None:
            raise InputError("--n-lights needs a light set: --lights band or hemisphere")
        lights = dataclasses.replace(lights, n=n)
    return default.replace(lights="scene" if lights is None else lights, tau=getattr(args, "tau", None),
                           dark_faces=getattr(args, "dark_faces", None),
                           unseen_faces=getattr(args, "unseen_faces", None)).check()


def _lights_name(settings: JndSettings) -> str:
    lights = settings.lights
    return "scene" if lights is None else f"{'band' if isinstance(lights, GrazingBandLights) else 'hemisphere'} {lights.n}"


def _progress(args: argparse.Namespace, label: str, unit: str = "vertex"):
    """A tqdm bar on a terminal (stderr), nothing when piped or with --json: ``update(done, total,
    note="")`` sets it (``note``: shown after the counts)."""
    if getattr(args, "json", False) or not sys.stderr.isatty():
        return None
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover - tqdm is a dependency
        return None
    bar = tqdm(total=0, desc=label, unit=unit, file=sys.stderr, leave=False)

    def update(done, total, note=""):
        bar.total = total
        bar.n = done
        if note:
            bar.set_postfix_str(note)
        bar.refresh()
        return True

    update.close = bar.close
    return update


_INPUT_SUFFIX = ".ply"


def _save_mesh(path: str, vertices, faces) -> str:
    """Write a processed mesh; a path without extension gets the input's format."""
    p = Path(path)
    if not p.suffix:
        p = p.with_suffix(_INPUT_SUFFIX)
    mesh = Mesh(np.asarray(vertices), np.asarray(faces))
    mesh.save(str(p))  # Mesh.save is atomic itself
    return str(p)


def _save_npz(path: str, **arrays) -> None:
    def write(tmp: Path):
        with open(tmp, "wb") as f:
            np.savez(f, **{k: np.asarray(v) for k, v in arrays.items()})

    atomic_write(path, write)


def _emit(args: argparse.Namespace, info: dict, lines: list[str]) -> int:
    if args.json:
        print(json.dumps(info))
    else:
        for line in lines:
            print(line)
    return 0


def cmd_jnd(args: argparse.Namespace) -> int:
    from .jnd import jnd

    path, mesh = _load(args.mesh)
    t0 = time.perf_counter()
    settings = _settings(args, JndSettings())
    r = jnd(mesh, _scene(args), settings=settings, progress=_progress(args, "jnd"))
    seconds = time.perf_counter() - t0
    t = np.asarray(r.threshold)
    info = {"mesh": str(path), "vertices": mesh.n_vertices, "lights": _lights_name(settings), "seconds": seconds,
            "saturated": int(np.count_nonzero(r.saturated)), "threshold": _summary(t),
            "threshold_relative": _summary(t / mesh.diagonal), "decided_by_dark_face": int(np.count_nonzero(r.decided_by_dark_face))}
    if args.npz:
        _save_npz(args.npz, threshold=t, saturated=np.asarray(r.saturated), light_index=np.asarray(r.light_index),
                  deciding_face=np.asarray(r.deciding_face))
        info["npz"] = args.npz
    if args.ply:
        from .ply import write_ply

        write_ply(args.ply, mesh.vertices, mesh.faces,
                  vertex_properties={"jnd": t, "jnd_relative": t / mesh.diagonal,
                                     "saturated": np.asarray(r.saturated, dtype=np.float64)})
        info["ply"] = args.ply
    st = info["threshold_relative"]
    return _emit(args, info, [f"{path}: {mesh.n_vertices:,} vertices, {info['lights']} light(s), {seconds:.2f} s",
                              f"JND / D: median {st['median']:.3g}, p5 {st['p5']:.3g}, p95 {st['p95']:.3g}; "
                              f"{info['saturated']:,} saturated"])


def cmd_visibility(args: argparse.Namespace) -> int:
    from .visibility import visibility

    path, mesh = _load(args.mesh)
    other = Mesh.load(args.distorted)
    distorted = np.asarray(other.vertices) if (other.n_vertices == mesh.n_vertices and
                                                np.array_equal(other.faces, mesh.faces)) else other
    v = visibility(mesh, distorted, _scene(args), p=args.p, settings=_settings(args, JndSettings()), probabilities=False)
    info = {"mesh": str(path), "distorted": args.distorted, "score": v.score, "visible": v.visible,
            "same_connectivity": not isinstance(distorted, Mesh), "theta": _summary(v.theta)}
    if args.npz:
        _save_npz(args.npz, theta=v.theta, threshold=v.threshold, displaced=v.displaced)
        info["npz"] = args.npz
    if args.ply:
        from .ply import write_ply

        write_ply(args.ply, mesh.vertices, mesh.faces, vertex_properties={"theta": v.theta, "jnd": v.threshold})
        info["ply"] = args.ply
    return _emit(args, info, [f"S = {v.score:.4g} ({'visible' if v.visible else 'invisible'}); "
                              f"theta median {info['theta'].get('median', 0):.3g}, max {info['theta'].get('max', 0):.3g}"])


def cmd_noise(args: argparse.Namespace) -> int:
    from .noise import calibrate_noise, inject_noise

    path, mesh = _load(args.mesh)
    scene = _scene(args)
    settings = _settings(args, JndSettings())
    if args.calibrate:
        cal = calibrate_noise(mesh, args.mode or "all", scene, direction=args.direction,
                              seed=args.seed, settings=settings, verify=True, progress=_progress(args, "noise (JND)"))
        info = {"mesh": str(path), "calibration": {m: {"beta": c.beta, "score": c.score, "mrms": c.mrms,
                                                        "mrms_relative": c.mrms_relative, "hausdorff": c.hausdorff}
                                                    for m, c in cal.items()}}
        lines = [f"{'mode':<10}{'beta':>11}{'S':>8}{'MRMS/D':>11}"] + [
            f"{m:<10}{c.beta:>11.4g}{c.score:>8.4f}{c.mrms_relative:>11.3g}" for m, c in cal.items()]
        return _emit(args, info, lines)
    if args.mode == "all":
        raise InputError("noise: --mode all needs --calibrate")
    args.mode = args.mode or "jnd"
    noise = inject_noise(mesh, args.mode, args.beta, direction=args.direction, seed=args.seed, scene=scene,
                         settings=settings, progress=_progress(args, "noise (JND)"))
    info = {"mesh": str(path), "mode": args.mode, "beta": args.beta, "seed": args.seed,
            "magnitude": _summary(noise.magnitude)}
    if args.out:
        info["out"] = _save_mesh(args.out, noise.vertices, mesh.faces)
    return _emit(args, info, [f"{args.mode} noise, beta {args.beta:g}: magnitude median {info['magnitude']['median']:.3g}"
                              + (f" -> {info['out']}" if args.out else "")])


def cmd_quantize(args: argparse.Namespace) -> int:
    from .quantization import DEFAULT_SETTINGS, select_quantization

    path, mesh = _load(args.mesh)
    settings = _settings(args, DEFAULT_SETTINGS)
    if args.bits is not None:
        # One given level: its score, and the quantized mesh.
        from .quantization import level_visibility, quantization_grid

        grid = quantization_grid(mesh)
        score, _ = level_visibility([mesh], grid, args.bits, _scene(args), settings)
        info = {"mesh": str(path), "bits": args.bits, "score": score, "visible": score > 1.0, "step": grid.step(args.bits)}
        if args.out:
            info["out"] = _save_mesh(args.out, grid.quantize(mesh.vertices, args.bits), mesh.faces)
        return _emit(args, info, [f"{args.bits} bits per coordinate: S = {score:.4g} ({'visible' if score > 1 else 'invisible'})"])
    q = select_quantization(mesh, _scene(args), bits=_bits(args), settings=settings,
                            progress=_progress(args, "quantize (JND per level)"))
    info = {"mesh": str(path), "bits": q.bits, "scores": {str(b): s for b, s in q.scores.items()},
            "step": q.step, "origin": q.grid.origin.tolist(), "side": q.grid.side, "gltfpack_vp": q.gltfpack_vp}
    if args.out and q.bits is not None:
        info["out"] = _save_mesh(args.out, q.grid.quantize(mesh.vertices, q.bits), mesh.faces)
    if args.draco and q.bits is not None:
        from .draco import encode_draco

        d = encode_draco(mesh, args.draco, _scene(args), bits=q.bits, settings=settings, grid=q.grid)
        info["draco"] = {"path": args.draco, "bytes": d.size, "score": d.score}
    if args.plot:
        from .plots import plot_quantization

        plot_quantization(q, path=args.plot, title=f"{path.name}: visibility score by quantization level")
        info["plot"] = args.plot
    scores = ", ".join(f"{b}: {s:.3g}" for b, s in sorted(q.scores.items()))
    return _emit(args, info, [f"optimal level: {q.bits} bits per coordinate (gltfpack -vp {q.gltfpack_vp})",
                              f"S by level tried: {scores}"])


def cmd_subdivide(args: argparse.Namespace) -> int:
    from .subdivision import adaptive_subdivide

    path, mesh = _load(args.mesh)
    bar = _progress(args, "subdivide")
    s = adaptive_subdivide(mesh, _scene(args), max_faces=args.max_faces, criterion=args.criterion,
                           progress=(lambda r, n: bar(r, args.max_rounds)) if bar else None, max_rounds=args.max_rounds)
    info = {"mesh": str(path), "faces_per_round": s.faces_per_round, "vertices": s.mesh.n_vertices,
            "budget_reached": s.budget_reached, "selected_faces": s.selected_faces, "seconds": s.seconds}
    if args.out:
        info["out"] = _save_mesh(args.out, s.mesh.vertices, s.mesh.faces)
    return _emit(args, info, [f"{mesh.n_faces:,} -> {s.mesh.n_faces:,} faces in {s.rounds} rounds, {s.seconds * 1e3:.1f} ms"
                              + (" (budget reached)" if s.budget_reached else "")])


def cmd_simplify(args: argparse.Namespace) -> int:
    from .simplification import simplify

    path, mesh = _load(args.mesh)
    s = simplify(mesh, _scene(args), target_faces=args.target_faces, settings=_settings(args, JndSettings()),
                 progress=_progress(args, "simplify (JND)"))
    info = {"mesh": str(path), "faces": s.mesh.n_faces, "score": s.score, "margin": s.margin}
    if args.out:
        info["out"] = _save_mesh(args.out, s.mesh.vertices, s.mesh.faces)
    return _emit(args, info, [f"{mesh.n_faces:,} -> {s.mesh.n_faces:,} faces, S = {s.score:.3g}"])


RENDER_VALUES = ("shading", "jnd", "contrast", "normalized_contrast", "regularity", "threshold", "frequency")


def cmd_render(args: argparse.Namespace) -> int:
    from .render import _colormap, render

    if args.values != "shading":
        _colormap(args.colormap)  # before the work: an unknown name raised KeyError after the JND
    path, mesh = _load(args.mesh)
    scene = _scene(args)
    values, label = None, args.values
    if args.values == "jnd":
        from .jnd import jnd

        values = np.asarray(jnd(mesh, scene, settings=_settings(args, JndSettings()),
                                progress=_progress(args, "jnd")).threshold) / mesh.diagonal
        label = "JND / D"
    elif args.values != "shading":
        values = np.asarray(getattr(analyze(mesh, scene), args.values))
        if args.values in ("normalized_contrast", "threshold", "contrast"):
            values = np.log10(np.where(values > 0, values, np.nan))
            label = f"log10 {args.values}"
    out = args.out or f"{path.stem}_{args.values}.png"
    img = render(mesh, scene, values=values, colormap=args.colormap, path=out, width=args.width, height=args.height,
                 label=label)
    info = {"mesh": str(path), "png": out, "values": args.values, "width": img.width, "height": img.height}
    return _emit(args, info, [f"{out}: {img.width} x {img.height}, {args.values}"])


def cmd_csf(args: argparse.Namespace) -> int:
    from .model import csf_peak
    from .plots import plot_csf, plot_masking

    scene = _scene(args)
    out = args.out or "csf.png"
    plot_csf(scene, path=out)
    files = [out]
    if args.masking:
        plot_masking(scene, path=args.masking)
        files.append(args.masking)
    lum = scene.display.peak_luminance * scene.light.energy
    f, S = csf_peak(lum, scene)
    info = {"png": files, "global_luminance": lum, "peak_frequency": f, "peak_sensitivity": S}
    return _emit(args, info, [f"CSF at {lum:g} cd/m²: peak {S:.4g} at {f:.3g} cpd; wrote {', '.join(files)}"])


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
    scene = _scene(args)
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
    arrays = {name: np.asarray(getattr(result, name)) for name in fields}
    if args.npz:
        _save_npz(args.npz, **arrays)
        info["npz"] = args.npz
    if args.ply:
        if not per_face:
            raise InputError("analyze --ply: flat shading is analyzed per edge; use --npz")
        from .ply import write_ply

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


def cmd_batch(args: argparse.Namespace) -> int:
    from . import batch

    from .quantization import DEFAULT_SETTINGS

    scene = _scene(args)
    settings = _settings(args, DEFAULT_SETTINGS if args.task == "quantize" else JndSettings())
    bits = _bits(args)
    bar = _progress(args, f"batch {args.task}", unit="mesh")

    def progress(done, total, row):
        if bar is not None:
            bar(done, total, row["name"][:24])

    client = cluster = None
    try:
        if args.dask or args.scheduler:
            from distributed import Client, LocalCluster

            if args.scheduler:
                client = Client(args.scheduler)
            else:
                cluster = LocalCluster(n_workers=args.workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
                                       dashboard_address=None)
                client = Client(cluster)
        rows = batch.run(args.input, args.task, scene, client=client, out_dir=args.out, workers=args.workers,
                         threads=args.threads, settings=settings, bits=bits, progress=progress)
    finally:
        if bar is not None:
            bar.close()
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    failed = [r for r in rows if r["status"] != "ok"]
    info = {"task": args.task, "out": args.out, "meshes": len(rows), "failed": len(failed),
            "cached": sum(bool(r["cached"]) for r in rows), "rows": rows}
    key = {"analyze": "visible_faces", "jnd": "median_jnd", "quantize": "bits"}[args.task]
    lines = [f"{'mesh':<28}{'status':<8}{'vertices':>10}{key:>15}{'seconds':>10}"]
    for r in rows:
        value = r.get(key)
        shown = "" if value is None else f"{value:.4g}" if isinstance(value, float) else str(value)
        lines.append(f"{r['name'][:27]:<28}{r['status'] + ('*' if r['cached'] else ''):<8}"
                     f"{'' if r['vertices'] is None else r['vertices']:>10}{shown:>15}"
                     f"{'' if r['seconds'] is None else format(r['seconds'], '.2f'):>10}")
    lines.append(f"{len(rows)} meshes, {len(failed)} failed, {info['cached']} reused (*); summary in "
                 f"{Path(args.out) / 'summary.csv'}")
    for r in failed:
        lines.append(f"  {r['name']}: {r['error']}")
    _emit(args, info, lines)
    return 1 if failed else 0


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
    _common(p)
    p.add_argument("--ply", help="write the mesh with the per-face results (and a colour map) to this PLY")
    p.add_argument("--npz", help="write the per-face (per-edge, flat) arrays to this .npz")
    p.set_defaults(func=cmd_analyze)

    p = sub.add_parser("jnd", help="per-vertex JND profile (paper §5.1)")
    _common(p, model=True)
    p.add_argument("--npz", help="write threshold, saturated, light_index, deciding_face to this .npz")
    p.add_argument("--ply", help="write the mesh with per-vertex jnd (and a colour map) to this PLY")
    p.set_defaults(func=cmd_jnd)
    p = sub.add_parser("visibility", help="visibility score S of a distorted mesh against the reference (Eqs. 18-19)")
    _common(p, model=True)
    p.add_argument("distorted", help="the distorted mesh (same connectivity, or any: closest points)")
    p.add_argument("--p", type=float, default=2.0, help="Minkowski exponent (default 2)")
    p.add_argument("--npz", help="write theta, threshold, displaced to this .npz")
    p.add_argument("--ply", help="write the reference mesh with per-vertex theta (and a colour map) to this PLY")
    p.set_defaults(func=cmd_visibility)
    p = sub.add_parser("noise", help="inject noise (Eqs. 16-17), or --calibrate it to S = 1")
    _common(p, model=True)
    p.add_argument("--mode", choices=["uniform", "roughness", "jnd", "all"],
                   help="default: jnd (injection), all (--calibrate)")
    p.add_argument("--beta", type=float, default=1.0)
    p.add_argument("--direction", choices=["normal", "random"], default="normal")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--calibrate", action="store_true", help="find each mode's beta at S = 1 and its MRMS")
    p.add_argument("--out", help="write the noisy mesh here")
    p.set_defaults(func=cmd_noise)
    p = sub.add_parser("quantize", help="lowest invisible quantization level (paper §5.2)")
    _common(p, model=True)
    _bit_options(p)
    p.add_argument("--bits", type=int, help="evaluate only this level (score, and --out the quantized mesh)")
    p.add_argument("--out", help="write the quantized mesh here")
    p.add_argument("--draco", help="also write a Draco file at that level (checked after decoding)")
    p.add_argument("--plot", help="plot S against the levels tried, the optimum marked (Fig. 10), to this PNG")
    p.set_defaults(func=cmd_quantize)
    p = sub.add_parser("subdivide", help="perceptually adaptive subdivision (paper §5.3)")
    _common(p)
    p.add_argument("--max-faces", type=int, help="face budget")
    p.add_argument("--criterion", choices=["visibility", "contour"], default="visibility")
    p.add_argument("--max-rounds", type=int, default=10)
    p.add_argument("--out", help="write the refined mesh here")
    p.set_defaults(func=cmd_subdivide)
    p = sub.add_parser("simplify", help="perceptual simplification (the paper's supplementary)")
    _common(p, model=True)
    p.add_argument("--target-faces", type=int)
    p.add_argument("--out", help="write the simplified mesh here")
    p.set_defaults(func=cmd_simplify)
    p = sub.add_parser("render", help="PNG of the mesh as the model sees it, or a map of a per-face/vertex result")
    _common(p, model=True)
    p.add_argument("--values", choices=RENDER_VALUES, default="shading")
    p.add_argument("--colormap", default="viridis")
    p.add_argument("--width", type=int)
    p.add_argument("--height", type=int)
    p.add_argument("--out", help="PNG path (default: MESH_VALUES.png)")
    p.set_defaults(func=cmd_render)
    p = sub.add_parser("batch", help="one task per mesh over a directory or manifest, locally or on Dask",
                       description="Run --task on every mesh of DIR (files with a supported extension) or of a "
                                   "MANIFEST (one path per line); write NAME.TASK.json/.npz per mesh and "
                                   "summary.csv/.json to --out. A re-run skips complete results (resumes).")
    p.add_argument("input", help="directory of meshes, or a manifest file")
    p.add_argument("--task", choices=["analyze", "jnd", "quantize"], required=True)
    p.add_argument("--out", required=True, help="results directory")
    p.add_argument("--json", action="store_true", help="print the summary rows as one JSON object on stdout")
    e = p.add_argument_group("engine (default: a local process pool)")
    e.add_argument("--workers", type=int, help="local worker processes (default: one per core; 1: in this process)")
    e.add_argument("--threads", type=int, help="OpenMP threads per worker (default: cores / workers; Dask: 1)")
    x = e.add_mutually_exclusive_group()
    x.add_argument("--dask", choices=["local"], help="run on a Dask LocalCluster of --workers processes")
    x.add_argument("--scheduler", help="run on the Dask scheduler at this address (tcp://host:port)")
    _scene_options(p, model=True)
    _bit_options(p)
    p.set_defaults(func=cmd_batch)
    p = sub.add_parser("csf", help="plot the contrast sensitivity (Eq. 9) and, with --masking, the masking (Eq. 13)")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout and nothing else")
    g = p.add_argument_group("scene")
    g.add_argument("--config")
    g.add_argument("--luminance", type=float)
    g.add_argument("--energy", type=float)
    p.add_argument("--out", help="CSF plot (default: csf.png)")
    p.add_argument("--masking", help="also plot the masking curves to this PNG")
    p.set_defaults(func=cmd_csf)
    return parser


def _common(p: argparse.ArgumentParser, model: bool = False) -> None:
    """The mesh, --json and the scene options every model command takes."""
    p.add_argument("mesh", nargs="?", help="mesh file (default: the bundled sample mesh)")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout and nothing else")
    _scene_options(p, model)


def _bit_options(p: argparse.ArgumentParser) -> None:
    """The quantization levels tried (default: jndmesh.quantization.DEFAULT_BITS)."""
    from .quantization import DEFAULT_BITS

    p.add_argument("--min-bits", type=int, help=f"lowest level tried (default {min(DEFAULT_BITS)})")
    p.add_argument("--max-bits", type=int, help=f"highest level tried (default {max(DEFAULT_BITS)})")


def _bits(args: argparse.Namespace) -> range:
    from .quantization import DEFAULT_BITS

    lo = min(DEFAULT_BITS) if args.min_bits is None else args.min_bits
    hi = max(DEFAULT_BITS) if args.max_bits is None else args.max_bits
    if lo > hi:
        raise InputError("--min-bits must not exceed --max-bits")
    return range(lo, hi + 1)


def _scene_options(p: argparse.ArgumentParser, model: bool = False) -> None:
    g = p.add_argument_group("scene (over --config)")
    g.add_argument("--config", help="scene file (.toml or .json, see jndmesh.Scene.save)")
    g.add_argument("--distance-cm", type=float, help="eye to display distance")
    g.add_argument("--display", help="WIDTHxHEIGHT@DIAGONALin, e.g. 1600x1200@20in")
    g.add_argument("--luminance", type=float, help="display peak luminance, cd/m²")
    g.add_argument("--light", help="dir:x,y,z (towards the light) or point:x,y,z")
    g.add_argument("--energy", type=float, help="light energy")
    g.add_argument("--fov", type=float, help="camera vertical field of view, degrees")
    if model:
        # Left out, each keeps the command's own default (jndmesh.JndSettings, or the application's:
        # quantize ignores the faces the camera does not see).
        j = p.add_argument_group("JND settings (default: the command's, see jndmesh.JndSettings)")
        j.add_argument("--lights", choices=["scene", "band", "hemisphere"],
                       help="the JND's lights: the scene's, or a light-independent set")
        j.add_argument("--n-lights", type=int, help="lights in the set (default: GrazingBandLights' / HemisphereLights')")
        j.add_argument("--tau", type=float, help="detection probability of the threshold")
        j.add_argument("--dark-faces", choices=["count", "ignore"], help="faces unlit before the move")
        j.add_argument("--unseen-faces", choices=["count", "ignore"],
                       help="faces the camera does not see (quantize and batch quantize ignore them)")


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except KeyboardInterrupt:
        print(f"jndmesh {args.command}: interrupted", file=sys.stderr)
        return 130
    except (Error, OSError, ValueError, TypeError, OverflowError) as exc:
        # One line whatever failed (an option beyond what the core takes gave pybind11's many-line
        # "incompatible function arguments", with the whole scene); --debug shows the traceback.
        if args.debug:
            raise
        print(f"jndmesh {args.command}: error: {' '.join(str(exc).split())[:500]}", file=sys.stderr)
        return 1
