"""JND profile benchmark (reference search, normal direction; smooth and flat shading)
on the shared real meshes, with 1 and 2 threads.

    python benchmarks/bench_jnd.py [--repeat 1] [--meshes DIR] [--max-vertices 60000]

Prints vertices per second for the fixed light, and (on meshes up to --max-set-vertices) for the
light-independent settings: 64 grazing-band and 64 hemisphere lights (smooth), 32 band lights (flat). The fast mode of the JND issue is
not implemented yet; its rows will join this table.
"""

from __future__ import annotations

import time

import jndmesh
from _common import mesh_paths, parser, print_header


def main() -> None:
    ap = parser(__doc__, repeat=1)
    ap.add_argument("--max-vertices", type=int, default=60000)
    ap.add_argument("--max-set-vertices", type=int, default=3000)
    args = ap.parse_args()
    paths = mesh_paths(args.meshes)
    print(f"jndmesh {jndmesh.__version__}, reference search, normal direction, best of {args.repeat}")
    print_header(f"{'mesh':<22}{'lights':<14}{'vertices':>10}{'thr':>4}{'seconds':>10}{'vertices/s':>12}"
                 f"{'saturated':>11}{'median t/D':>12}")
    for path in paths:
        mesh = jndmesh.Mesh.load(path)
        if mesh.n_vertices > args.max_vertices:
            continue
        smooth, flat = jndmesh.Scene(), jndmesh.Scene(shading="flat")
        settings = [("front", smooth, None), ("flat front", flat, None)]
        if mesh.n_vertices <= args.max_set_vertices:
            settings += [("64 band", smooth, jndmesh.GrazingBandLights(n=64)),
                         ("64 hemi", smooth, jndmesh.HemisphereLights(n=64)),
                         ("flat 32 band", flat, jndmesh.GrazingBandLights(n=32))]
        for label, scene, lights in settings:
            for n in (1, 2):
                jndmesh.set_num_threads(n)
                best, result = float("inf"), None
                for _ in range(args.repeat):
                    t0 = time.perf_counter()
                    result = jndmesh.jnd(mesh, scene, lights=lights)
                    best = min(best, time.perf_counter() - t0)
                lit = ~result.saturated
                median = float(sorted(result.threshold[lit])[lit.sum() // 2]) / mesh.diagonal if lit.any() else float("nan")
                print(f"{path.name:<22}{label:<14}{mesh.n_vertices:>10,}{n:>4}{best:>10.2f}{mesh.n_vertices / best:>12,.0f}"
                      f"{result.saturated.mean():>10.1%}{median:>12.2e}")
    jndmesh.set_num_threads(0)


if __name__ == "__main__":
    main()
