"""Perceptual simplification benchmark (issue #6): on the shared real meshes (default scene, 2 threads),
the perceptual simplification (no target: as much as stays invisible) against the plain quadric
decimation held to the same score (the smallest face count whose S <= 1, by bisection).

    python benchmarks/bench_simplification.py [--meshes DIR] [--mesh bimba_2502] [--max-vertices 15000]
"""

from __future__ import annotations

import os
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import jndmesh
from _common import mesh_paths, parser, print_header


def smallest_invisible_quadric(mesh, lo, hi):
    evaluations = 0
    while hi - lo > max(8, lo // 50):
        mid = (lo + hi) // 2
        evaluations += 1
        if jndmesh.visibility(mesh, jndmesh.quadric_decimate(mesh, mid), probabilities=False).score <= 1.0:
            hi = mid
        else:
            lo = mid
    return hi, evaluations


def main() -> None:
    ap = parser(__doc__, repeat=1)
    ap.add_argument("--mesh", action="append", help="only these meshes (file stem); repeatable")
    ap.add_argument("--max-vertices", type=int, default=15000)
    args = ap.parse_args()
    jndmesh.set_num_threads(2)
    print(f"jndmesh {jndmesh.__version__}, default scene (front light), 2 threads")
    print_header(f"{'mesh':<20}{'faces in':>9}{'ours':>8}{'S':>7}{'margin':>8}{'decimations':>12}{'total s':>9}"
                 f"{'last C++ s':>11}{'quadric S<=1':>13}{'ours/quadric':>13}")
    for path in mesh_paths(args.meshes):
        if args.mesh and path.stem not in args.mesh:
            continue
        mesh = jndmesh.Mesh.load(path)
        if mesh.n_vertices > args.max_vertices:
            continue
        t0 = time.perf_counter()
        s = jndmesh.simplify(mesh)
        total = time.perf_counter() - t0
        plain, _ = smallest_invisible_quadric(mesh, s.mesh.n_faces, mesh.n_faces)
        print(f"{path.name:<20}{mesh.n_faces:>9,}{s.mesh.n_faces:>8,}{s.score:>7.3f}{s.margin:>8.2f}{len(s.attempts):>12}"
              f"{total:>9.2f}{s.seconds:>11.3f}{plain:>13,}{s.mesh.n_faces / plain:>13.2f}", flush=True)


if __name__ == "__main__":
    main()
