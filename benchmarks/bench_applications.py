"""Applications benchmark (issue #5): noise injection, its calibration, MRMS, the quantization level
search and Draco encoding on the shared real meshes, default scene, 2 threads.

    python benchmarks/bench_applications.py [--meshes DIR] [--mesh feline_49864] [--max-vertices 60000]
                                            [--levels] [--skip-draco]

Table 1, per mesh: seconds for roughness(), inject_noise (uniform, roughness, jnd), calibrate_noise (all
three modes, scene light, verified), mrms() between the mesh and its uniform noise, select_quantization
with the scene's light and light-independent (64 band lights, the issue's target: feline_49864 < 3 s),
and encode_draco (light-independent, including its check of the decoded positions).
Table 2 (--levels): the optimal level of every mesh under the default scene, light-independent and with
the scene light, with dark_faces "count" and "ignore", and the noise calibration (beta and MRMS / D per mode).
"""

from __future__ import annotations

import os
import tempfile
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import jndmesh
from _common import mesh_paths, parser, print_header


def timed(fn, repeat=1):
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main() -> None:
    ap = parser(__doc__, repeat=1)
    ap.add_argument("--max-vertices", type=int, default=60000)
    ap.add_argument("--mesh", action="append", help="only these meshes (file stem); repeatable")
    ap.add_argument("--levels", action="store_true", help="also print Table 2 (optimal levels, calibration)")
    ap.add_argument("--skip-draco", action="store_true")
    args = ap.parse_args()
    jndmesh.set_num_threads(2)
    band = jndmesh.GrazingBandLights()
    meshes = [(p, jndmesh.Mesh.load(p)) for p in mesh_paths(args.meshes) if not args.mesh or p.stem in args.mesh]
    meshes = [(p, m) for p, m in meshes if m.n_vertices <= args.max_vertices]
    print(f"jndmesh {jndmesh.__version__}, default scene, 2 threads, best of {args.repeat}; seconds")
    print_header(f"{'mesh':<22}{'vertices':>9}{'rough':>8}{'noise u':>9}{'noise r':>9}{'noise j':>9}{'calib':>8}"
                 f"{'mrms':>8}{'quant fixed':>12}{'bits':>5}{'quant band':>11}{'bits':>5}{'evals':>6}{'draco':>8}")
    for path, mesh in meshes:
        r = {}
        r["rough"], _ = timed(lambda: jndmesh.roughness(mesh), args.repeat)
        for mode in ("uniform", "roughness", "jnd"):
            r[mode], noise = timed(lambda: jndmesh.inject_noise(mesh, mode, beta=1e-3 if mode == "uniform" else 0.5), args.repeat)
        r["calib"], _ = timed(lambda: jndmesh.calibrate_noise(mesh), 1)
        noisy = jndmesh.inject_noise(mesh, "uniform", beta=1e-3 * mesh.diagonal).vertices
        r["mrms"], _ = timed(lambda: jndmesh.mrms(mesh, (noisy, mesh.faces)), args.repeat)
        r["qf"], qf = timed(lambda: jndmesh.select_quantization(mesh, lights=None), args.repeat)
        r["qb"], qb = timed(lambda: jndmesh.select_quantization(mesh, lights=band), args.repeat)
        r["draco"] = float("nan")
        if not args.skip_draco:
            with tempfile.TemporaryDirectory() as tmp:
                r["draco"], _ = timed(lambda: jndmesh.encode_draco(mesh, os.path.join(tmp, "m.drc"), lights=band), 1)
        print(f"{path.name:<22}{mesh.n_vertices:>9,}{r['rough']:>8.3f}{r['uniform']:>9.3f}{r['roughness']:>9.3f}"
              f"{r['jnd']:>9.3f}{r['calib']:>8.2f}{r['mrms']:>8.2f}{r['qf']:>12.2f}{qf.bits!s:>5}{r['qb']:>11.2f}"
              f"{qb.bits!s:>5}{len(qb.scores):>6}{r['draco']:>8.2f}", flush=True)

    if not args.levels:
        return
    print()
    print("optimal quantization level (bits per coordinate) under the default scene; noise calibration (scene light)")
    print_header(f"{'mesh':<22}{'band count':>11}{'band ignore':>12}{'fixed count':>12}{'fixed ignore':>13}"
                 f"{'beta uni':>10}{'beta rough':>11}{'MRMS/D uni':>11}{'rough':>9}{'jnd':>9}")
    for path, mesh in meshes:
        bits = [jndmesh.select_quantization(mesh, lights=lights, dark_faces=dark).bits
                for lights in (band, None) for dark in ("count", "ignore")]
        cal = jndmesh.calibrate_noise(mesh, verify=False)
        print(f"{path.name:<22}{bits[0]!s:>11}{bits[1]!s:>12}{bits[2]!s:>12}{bits[3]!s:>13}"
              f"{cal['uniform'].beta:>10.2e}{cal['roughness'].beta:>11.2e}{cal['uniform'].mrms_relative:>11.2e}"
              f"{cal['roughness'].mrms_relative:>9.2e}{cal['jnd'].mrms_relative:>9.2e}", flush=True)


if __name__ == "__main__":
    main()
