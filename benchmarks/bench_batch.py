"""Batch benchmark (issue #9): every shared mesh through `jndmesh.batch.run`, throughput with 1 and 2
workers (local process pool, and a Dask LocalCluster), each run into a fresh results folder.

    python benchmarks/bench_batch.py [--meshes DIR] [--task jnd] [--lights scene|band]

One worker gets every core as OpenMP threads; two workers get cores / 2 threads each, so both settings use
the whole machine: the ratio shows what running meshes side by side gains over threading inside one.
"""

from __future__ import annotations

import os
import tempfile
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import jndmesh
from _common import mesh_paths, parser, print_header


def main() -> None:
    ap = parser(__doc__, repeat=1)
    ap.add_argument("--task", choices=["analyze", "jnd", "quantize"], action="append")
    ap.add_argument("--lights", choices=["scene", "band"], default="scene", help="the JND's lights (jnd, quantize)")
    ap.add_argument("--no-dask", action="store_true")
    args = ap.parse_args()
    paths = mesh_paths(args.meshes)
    vertices = sum(jndmesh.Mesh.load(p).n_vertices for p in paths)
    lights = None if args.lights == "scene" else jndmesh.GrazingBandLights()
    cores = os.cpu_count() or 1
    print(f"jndmesh {jndmesh.__version__}: {len(paths)} meshes, {vertices:,} vertices, {cores} cores, lights {args.lights}")
    print_header(f"{'task':<10}{'engine':<22}{'workers':>8}{'threads':>8}{'seconds':>9}{'meshes/s':>10}{'vertices/s':>12}"
                 f"{'failed':>8}")
    engines = [("process pool", 1), ("process pool", 2)] + ([] if args.no_dask else [("dask LocalCluster", 2)])
    for task in args.task or ["analyze", "jnd", "quantize"]:
        for engine, workers in engines:
            with tempfile.TemporaryDirectory() as out:
                client = cluster = None
                if engine.startswith("dask"):
                    from distributed import Client, LocalCluster

                    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
                    client = Client(cluster)
                threads = max(1, cores // workers)
                t0 = time.perf_counter()
                rows = jndmesh.batch.run(paths, task, client=client, out_dir=out, workers=workers, threads=threads,
                                         lights=lights)
                seconds = time.perf_counter() - t0
                if client is not None:
                    client.close()
                    cluster.close()
            failed = sum(r["status"] != "ok" for r in rows)
            print(f"{task:<10}{engine:<22}{workers:>8}{threads:>8}{seconds:>9.2f}{len(rows) / seconds:>10.2f}"
                  f"{vertices / seconds:>12,.0f}{failed:>8}", flush=True)


if __name__ == "__main__":
    main()
