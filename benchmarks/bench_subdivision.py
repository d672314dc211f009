"""Adaptive subdivision benchmark (issue #6): the refinement itself (C++ wall time, best of --repeat),
on bimba_2502 (the paper's Fig. 13: 3.5k -> 30k vertices in 9 ms; the issue's target: < 20 ms) and the
other shared meshes, 1 and 2 threads.

    python benchmarks/bench_subdivision.py [--repeat 5] [--meshes DIR] [--mesh bimba_2502]

Settings: "budget 60k" stops at 60,000 faces (about the paper's 30k vertices); "until invisible" runs the
criterion to the end (faces up to a pixel across are not refined); "viewer 4x" is the same at 200 cm;
"contour 60k" is the comparison criterion with the same budget.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import jndmesh
from _common import mesh_paths, parser, print_header

SETTINGS = [
    ("budget 60k", {"max_faces": 60_000}, None),
    ("until invisible", {}, None),
    ("viewer 4x", {}, lambda: jndmesh.Scene(viewer=jndmesh.Viewer(distance_cm=200))),
    ("contour 60k", {"max_faces": 60_000, "criterion": "contour"}, None),
]


def main() -> None:
    ap = parser(__doc__, repeat=5)
    ap.add_argument("--mesh", action="append", help="only these meshes (file stem); repeatable")
    ap.add_argument("--max-vertices", type=int, default=20000)
    args = ap.parse_args()
    print(f"jndmesh {jndmesh.__version__}, default scene, C++ wall time of the refinement, best of {args.repeat}")
    print_header(f"{'mesh':<20}{'setting':<17}{'faces in':>9}{'faces out':>10}{'verts out':>10}{'rounds':>7}"
                 f"{'left':>7}{'1 thread ms':>12}{'2 threads ms':>13}")
    for path in mesh_paths(args.meshes):
        if args.mesh and path.stem not in args.mesh:
            continue
        mesh = jndmesh.Mesh.load(path)
        if mesh.n_vertices > args.max_vertices:
            continue
        for label, kw, scene in SETTINGS:
            sc = scene() if scene else None
            times = {}
            for threads in (1, 2):
                jndmesh.set_num_threads(threads)
                runs = [jndmesh.adaptive_subdivide(mesh, sc, **kw) for _ in range(args.repeat)]
                times[threads] = min(r.seconds for r in runs) * 1e3
            r = runs[-1]
            print(f"{path.name:<20}{label:<17}{mesh.n_faces:>9,}{r.mesh.n_faces:>10,}{r.mesh.n_vertices:>10,}{r.rounds:>7}"
                  f"{r.selected_faces:>7,}{times[1]:>12.1f}{times[2]:>13.1f}", flush=True)
    jndmesh.set_num_threads(0)


if __name__ == "__main__":
    main()
