"""Memory benchmark (issue #8): peak resident memory of `jnd` on a ~1M-face mesh (the largest shared mesh
subdivided 1-to-4 by libigl's upsample), scene light and a light set, measured in a fresh child process
each so that one run's peak does not hide another's.

    python benchmarks/bench_memory.py [--meshes DIR] [--mesh igea_134345] [--lights scene band]
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

from _common import parser

CHILD = r"""
import json, resource, sys, time
import numpy as np, igl, jndmesh
path, lights = sys.argv[1], sys.argv[2]
m = jndmesh.Mesh.load(path)
V, F = igl.upsample(np.asarray(m.vertices, dtype=np.float64), np.asarray(m.faces, dtype=np.int64))
mesh = jndmesh.Mesh(V, F)
del V, F, m
base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
t = time.perf_counter()
r = jndmesh.jnd(mesh, lights=None if lights == "scene" else jndmesh.GrazingBandLights(n=16))
seconds = time.perf_counter() - t
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(json.dumps({"vertices": mesh.n_vertices, "faces": mesh.n_faces, "seconds": seconds,
                  "rss_before_mib": base, "peak_rss_mib": peak}))
"""


def main() -> None:
    ap = parser(__doc__, repeat=1)
    ap.add_argument("--mesh", default="igea_134345")
    ap.add_argument("--lights", nargs="+", default=["scene", "band16"])
    args = ap.parse_args()
    path = args.meshes / f"{args.mesh}.ply"
    print(f"{'setting':<10}{'vertices':>11}{'faces':>11}{'seconds':>9}{'RSS before jnd MiB':>20}{'peak RSS MiB':>14}")
    for lights in args.lights:
        out = subprocess.run([sys.executable, "-c", CHILD, str(path), lights], capture_output=True, text=True,
                             env={**os.environ, "OPENBLAS_NUM_THREADS": "1"}, check=True).stdout
        r = json.loads(out.strip().splitlines()[-1])
        print(f"{lights:<10}{r['vertices']:>11,}{r['faces']:>11,}{r['seconds']:>9.1f}{r['rss_before_mib']:>20.0f}"
              f"{r['peak_rss_mib']:>14.0f}", flush=True)


if __name__ == "__main__":
    main()
