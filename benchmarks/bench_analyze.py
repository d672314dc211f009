"""Per-face analysis benchmark (`jndmesh.analyze`): all quantities, smooth shading, the default
scene (front directional light), on the shared real meshes, with 1 and 2 threads.

    python benchmarks/bench_analyze.py [--repeat 5] [--meshes DIR] [--light directional|point]

Prints, per mesh, the best-of-`repeat` wall time of the Python call, the C++ time measured inside the
call (FaceAnalysis.seconds), their difference (Python overhead: argument conversion, result wrapping)
and faces per second.
"""

from __future__ import annotations

import time

import jndmesh
from _common import mesh_paths, parser, print_header


def main() -> None:
    ap = parser(__doc__, repeat=5)
    ap.add_argument("--light", choices=["directional", "point"], default="directional")
    ap.add_argument("--only", default=None, help="substring of the mesh names to run")
    args = ap.parse_args()
    paths = mesh_paths(args.meshes)
    if args.only:
        paths = [p for p in paths if args.only in p.name]
    print(f"jndmesh {jndmesh.__version__}, light {args.light}, best of {args.repeat}")
    print_header(f"{'mesh':<22}{'faces':>9}{'thr':>4}{'python ms':>11}{'C++ ms':>9}{'overhead':>10}{'Mfaces/s':>10}")
    for path in paths:
        mesh = jndmesh.Mesh.load(path)
        scene = jndmesh.Scene()
        if args.light == "point":
            lo, hi = mesh.bounds
            scene = jndmesh.Scene(light=jndmesh.PointLight(position=tuple(hi + (hi - lo)), energy=1.0))
        for n in (1, 2):
            jndmesh.set_num_threads(n)
            best_py, best_cpp = float("inf"), float("inf")
            for _ in range(args.repeat):
                t0 = time.perf_counter()
                result = jndmesh.analyze(mesh, scene)
                dt = time.perf_counter() - t0
                if dt < best_py:
                    best_py, best_cpp = dt, result.seconds
            over = (best_py - best_cpp) / best_py
            print(f"{path.name:<22}{mesh.n_faces:>9,}{n:>4}{best_py * 1e3:>11.1f}{best_cpp * 1e3:>9.1f}"
                  f"{over:>9.1%}{mesh.n_faces / best_py / 1e6:>10.2f}")
    jndmesh.set_num_threads(0)


if __name__ == "__main__":
    main()
