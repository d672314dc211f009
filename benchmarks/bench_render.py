"""Rasterizer benchmark (issue #7): rendering the shared real meshes at the display's 1600 x 1200, with 1
and 2 threads (C++ wall time, best of --repeat; the issue's target: well under a second for 100k faces).

    python benchmarks/bench_render.py [--repeat 5] [--meshes DIR] [--mesh feline_49864]
"""

from __future__ import annotations

import jndmesh
from _common import mesh_paths, parser, print_header


def main() -> None:
    ap = parser(__doc__, repeat=5)
    ap.add_argument("--mesh", action="append", help="only these meshes (file stem); repeatable")
    args = ap.parse_args()
    print(f"jndmesh {jndmesh.__version__}, 1600 x 1200, default scene, best of {args.repeat}")
    print_header(f"{'mesh':<22}{'faces':>9}{'covered':>9}{'1 thread ms':>13}{'2 threads ms':>14}")
    for path in mesh_paths(args.meshes):
        if args.mesh and path.stem not in args.mesh:
            continue
        mesh = jndmesh.Mesh.load(path)
        times = {}
        for threads in (1, 2):
            jndmesh.set_num_threads(threads)
            runs = [jndmesh.rasterize(mesh) for _ in range(args.repeat)]
            times[threads] = min(r["seconds"] for r in runs) * 1e3
        covered = float((runs[-1]["face"] >= 0).mean())
        print(f"{path.name:<22}{mesh.n_faces:>9,}{covered:>9.1%}{times[1]:>13.1f}{times[2]:>14.1f}", flush=True)
    jndmesh.set_num_threads(0)


if __name__ == "__main__":
    main()
