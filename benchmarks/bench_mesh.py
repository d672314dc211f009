"""Mesh construction benchmark: reading a file and building a Mesh from arrays (validation, OpenMesh
half-edge structure, normals, one- and two-ring tables, face adjacency), on the shared real meshes,
with 1 and 2 threads.

    python benchmarks/bench_mesh.py [--repeat 5] [--meshes DIR]

Prints a table; the time is the best of --repeat runs.
"""

from __future__ import annotations

import time

import numpy as np

import jndmesh
from _common import mesh_paths, parser, print_header


def best_of(repeat: int, fn) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    ap = parser(__doc__, repeat=5)
    args = ap.parse_args()
    paths = mesh_paths(args.meshes)
    print(f"jndmesh {jndmesh.__version__}, OpenMP {jndmesh.has_openmp()}, best of {args.repeat}")
    print_header(f"{'mesh':<22}{'faces':>9}{'load ms':>10}{'build 1T ms':>13}{'build 2T ms':>13}{'speed-up':>10}{'Mfaces/s 2T':>13}")
    for path in paths:
        mesh = jndmesh.Mesh.load(path)
        V = np.array(mesh.vertices)
        F = np.array(mesh.faces)
        t_load = best_of(args.repeat, lambda: jndmesh.Mesh.load(path))
        times = {}
        for n in (1, 2):
            jndmesh.set_num_threads(n)
            times[n] = best_of(args.repeat, lambda: jndmesh.Mesh(V, F))
        jndmesh.set_num_threads(0)
        print(
            f"{path.name:<22}{mesh.n_faces:>9,}{t_load * 1e3:>10.1f}{times[1] * 1e3:>13.1f}{times[2] * 1e3:>13.1f}"
            f"{times[1] / times[2]:>10.2f}{mesh.n_faces / times[2] / 1e6:>13.2f}"
        )


if __name__ == "__main__":
    main()
