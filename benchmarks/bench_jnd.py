"""JND profile benchmark on the shared real meshes (normal direction, default scene: front light,
smooth shading), with 1 and 2 threads.

    python benchmarks/bench_jnd.py [--repeat 1] [--meshes DIR] [--mesh feline_49864] [--max-vertices 60000] [--fields]

Table 1, the fast search (the default) on every mesh up to --max-vertices: vertices per second for the
front light, 64 grazing-band lights, 64 hemisphere lights (smooth shading), the front light and 32
band lights (flat shading, the predecessor's setting), a point light (smooth and flat); thread scaling (1-thread time / 2-thread time).
Table 2 (--fields): two direction fields under 64 band lights, jnd_many against one jnd call per field.
Table 3 (--floor): where the time goes, 2 threads: the mesh's analysis (the fixed light's c0, f0, r0), the
search with its scan cut off at the first grid point (scan_end = 1.5 scan_start: the analysis where the
search uses it, the fixed lights, and the per-vertex setup, every affected face's initial state under
every light and its silence bound, with the few evaluations of the vertices that can reach tau at the
first grid point; evaluations per vertex beside it), and the whole profile, beside the issue's target.
Table 4, the reference search on the smallest mesh (--reference-mesh), with the fast search's speed-up
and the largest relative difference of their thresholds.
The issue's targets (2 cores, feline_49864): front light < 0.1 s, 64 band < 1.0 s, flat 32 band < 0.4 s.
"""

from __future__ import annotations

import os
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # keep NumPy's BLAS threads off the two cores

import numpy as np

import jndmesh
from _common import mesh_paths, parser, print_header

SETTINGS = [
    ("front", {}, None),
    ("64 band", {}, lambda: jndmesh.GrazingBandLights(n=64)),
    ("64 hemi", {}, lambda: jndmesh.HemisphereLights(n=64)),
    ("flat front", {"shading": "flat"}, None),
    ("flat 32 band", {"shading": "flat"}, lambda: jndmesh.GrazingBandLights(n=32)),
    ("point", {"light": "point"}, None),
    ("flat point", {"shading": "flat", "light": "point"}, None),
]


def scene_for(mesh, scene_kw):
    """The setting's scene; "point": a point light 0.6 diagonals from the mesh's centre, up and to the right
    of the camera's axis (every face's light direction then varies across it)."""
    kw = dict(scene_kw)
    if kw.get("light") == "point":
        V = np.asarray(mesh.vertices)
        D = float(np.linalg.norm(V.max(0) - V.min(0)))
        d = np.array([0.3, 0.5, 0.8]) / np.linalg.norm([0.3, 0.5, 0.8])
        kw["light"] = jndmesh.PointLight(position=tuple(V.mean(0) + 0.6 * D * d))
    return jndmesh.Scene(**kw)


TARGETS = {"front": 0.1, "64 band": 1.0, "flat 32 band": 0.4}  # seconds, 2 threads, feline_49864


def timed(mesh, scene, lights, search, threads, repeat, **grid):
    jndmesh.set_num_threads(threads)
    best, result = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = jndmesh.jnd(mesh, scene, lights=lights() if lights else None, search=search, **grid)
        best = min(best, time.perf_counter() - t0)
    return best, result


def selected_meshes(paths, args):
    """(path, mesh) of the meshes --mesh names (all by default) up to --max-vertices."""
    for path in paths:
        if args.mesh and path.stem not in args.mesh:
            continue
        mesh = jndmesh.Mesh.load(path)
        if mesh.n_vertices <= args.max_vertices:
            yield path, mesh


def main() -> None:
    ap = parser(__doc__, repeat=1)
    ap.add_argument("--max-vertices", type=int, default=60000)
    ap.add_argument("--mesh", action="append", help="only these meshes (file stem); repeatable")
    ap.add_argument("--reference-mesh", default="bimba_2502", help="mesh of the reference comparison")
    ap.add_argument("--setting", action="append", help="only these settings (e.g. '64 band'); repeatable")
    ap.add_argument("--fields", action="store_true", help="also time jnd_many (two direction fields) against two jnd calls")
    ap.add_argument("--floor", action="store_true", help="also time the analysis and the search's setup alone")
    args = ap.parse_args()
    paths = mesh_paths(args.meshes)
    settings = [s for s in SETTINGS if not args.setting or s[0] in args.setting]
    print(f"jndmesh {jndmesh.__version__}, fast search, normal direction, best of {args.repeat}")
    print_header(f"{'mesh':<22}{'setting':<14}{'vertices':>10}{'1 thread s':>12}{'2 threads s':>12}{'vertices/s':>12}"
                 f"{'scaling':>9}{'evals/v':>9}{'saturated':>11}{'median t/D':>12}")
    profiles = {}  # (mesh, setting): the 2-thread time and result, reused by --floor
    for path, mesh in selected_meshes(paths, args):
        for label, scene_kw, lights in settings:
            scene = scene_for(mesh, scene_kw)
            t1, _ = timed(mesh, scene, lights, "fast", 1, args.repeat)
            t2, r = timed(mesh, scene, lights, "fast", 2, args.repeat)
            profiles[path.name, label] = t2, r
            lit = ~r.saturated
            median = float(np.median(r.threshold[lit])) / mesh.diagonal if lit.any() else float("nan")
            print(f"{path.name:<22}{label:<14}{mesh.n_vertices:>10,}{t1:>12.3f}{t2:>12.3f}{mesh.n_vertices / t2:>12,.0f}"
                  f"{t1 / t2:>9.2f}{r.evaluations / mesh.n_vertices:>9.1f}{r.saturated.mean():>10.1%}{median:>12.2e}", flush=True)

    if args.fields:
        # Several direction fields at once (jnd_many; the quantization search evaluates two levels so)
        # against one jnd call per field: 64 band lights, the normal and a seeded random field, 2 threads.
        print()
        print("two direction fields (normal, random) under 64 band lights, 2 threads: jnd_many vs one jnd per field")
        print_header(f"{'mesh':<22}{'vertices':>10}{'2 x jnd s':>12}{'jnd_many s':>12}{'saving':>9}")
        jndmesh.set_num_threads(2)
        for path, mesh in selected_meshes(paths, args):
            fields = ["normal", np.random.default_rng(0).normal(size=(mesh.n_vertices, 3))]
            band = jndmesh.GrazingBandLights(n=64)
            t0 = time.perf_counter()
            for f in fields:
                jndmesh.jnd(mesh, direction=f, lights=band)
            t_sep = time.perf_counter() - t0
            t0 = time.perf_counter()
            jndmesh.jnd_many(mesh, directions=fields, lights=band)
            t_many = time.perf_counter() - t0
            print(f"{path.name:<22}{mesh.n_vertices:>10,}{t_sep:>12.2f}{t_many:>12.2f}{1 - t_many / t_sep:>9.0%}", flush=True)

    if args.floor:
        # The parts every profile pays before its first probability evaluation (2 threads), beside the
        # whole profile timed in table 1.
        print()
        print("where the time goes, 2 threads: analysis, setup alone (scan_end = 1.5 scan_start), whole profile")
        print_header(f"{'mesh':<22}{'setting':<14}{'analysis s':>12}{'setup s':>10}{'saturated':>11}{'evals/v':>9}"
                     f"{'profile s':>11}{'evals/v':>9}{'target s':>10}")
        jndmesh.set_num_threads(2)
        start = jndmesh.jnd_defaults["scan_start"]
        for path, mesh in selected_meshes(paths, args):
            for label, scene_kw, lights in settings:
                scene = scene_for(mesh, scene_kw)
                ta = float("inf")
                for _ in range(args.repeat):
                    t0 = time.perf_counter()
                    jndmesh.analyze(mesh, scene)
                    ta = min(ta, time.perf_counter() - t0)
                ts, cut = timed(mesh, scene, lights, "fast", 2, args.repeat, scan_end=1.5 * start)
                tp, full = profiles[path.name, label]
                target = f"{TARGETS[label]:.1f}" if label in TARGETS and path.stem == "feline_49864" else ""
                n = mesh.n_vertices
                print(f"{path.name:<22}{label:<14}{ta:>12.3f}{ts:>10.3f}{cut.saturated.mean():>10.1%}"
                      f"{cut.evaluations / n:>9.2f}{tp:>11.3f}{full.evaluations / n:>9.1f}{target:>10}", flush=True)

    ref_path = next((p for p in paths if p.stem == args.reference_mesh), None)
    if ref_path is None:
        return
    mesh = jndmesh.Mesh.load(ref_path)
    print()
    print(f"reference against fast search on {ref_path.name} ({mesh.n_vertices:,} vertices), 2 threads")
    print_header(f"{'setting':<14}{'reference s':>12}{'ref v/s':>10}{'ref evals/v':>12}{'fast s':>10}{'speed-up':>10}"
                 f"{'max |rel diff|':>16}")
    for label, scene_kw, lights in settings:
        scene = scene_for(mesh, scene_kw)
        tr, ref = timed(mesh, scene, lights, "reference", 2, 1)
        tf, fast = timed(mesh, scene, lights, "fast", 2, args.repeat)
        diff = float(np.max(np.abs(fast.threshold / ref.threshold - 1)))
        print(f"{label:<14}{tr:>12.2f}{mesh.n_vertices / tr:>10,.0f}{ref.evaluations / mesh.n_vertices:>12.1f}{tf:>10.3f}"
              f"{tr / tf:>10.1f}{diff:>16.1e}", flush=True)
    jndmesh.set_num_threads(0)


if __name__ == "__main__":
    main()
