"""batch: one task per mesh over a directory or manifest, locally or on Dask."""

from __future__ import annotations

import os
from pathlib import Path

from ..settings import JndSettings
from .context import CommandContext, add_bit_options, add_scene_options
from .context import bits as bit_range


def run_batch(ctx: CommandContext) -> int:
    args = ctx.args
    from .. import batch

    from ..quantization import DEFAULT_SETTINGS

    scene = ctx.scene
    settings = ctx.settings(DEFAULT_SETTINGS if args.task == "quantize" else JndSettings())
    bits = bit_range(args)
    bar = ctx.progress(f"batch {args.task}", unit="mesh")

    def progress(done, total, row):
        if bar is not None:
            bar(done, total, row["name"][:24])

    client = cluster = None
    try:
        if args.dask or args.scheduler:
            from distributed import Client, LocalCluster

            if args.scheduler:
                client = Client(args.scheduler)
            else:
                cluster = LocalCluster(n_workers=args.workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
                                       dashboard_address=None)
                client = Client(cluster)
        rows = batch.run(args.input, args.task, scene, client=client, out_dir=args.out, workers=args.workers,
                         threads=args.threads, settings=settings, bits=bits, progress=progress)
    finally:
        if bar is not None:
            bar.close()
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    failed = [r for r in rows if r["status"] != "ok"]
    info = {"task": args.task, "out": args.out, "meshes": len(rows), "failed": len(failed),
            "cached": sum(bool(r["cached"]) for r in rows), "rows": rows}
    key = {"analyze": "visible_faces", "jnd": "median_jnd", "quantize": "bits"}[args.task]
    lines = [f"{'mesh':<28}{'status':<8}{'vertices':>10}{key:>15}{'seconds':>10}"]
    for r in rows:
        value = r.get(key)
        shown = "" if value is None else f"{value:.4g}" if isinstance(value, float) else str(value)
        lines.append(f"{r['name'][:27]:<28}{r['status'] + ('*' if r['cached'] else ''):<8}"
                     f"{'' if r['vertices'] is None else r['vertices']:>10}{shown:>15}"
                     f"{'' if r['seconds'] is None else format(r['seconds'], '.2f'):>10}")
    lines.append(f"{len(rows)} meshes, {len(failed)} failed, {info['cached']} reused (*); summary in "
                 f"{Path(args.out) / 'summary.csv'}")
    for r in failed:
        lines.append(f"  {r['name']}: {r['error']}")
    ctx.emit(info, lines)
    return 1 if failed else 0


def register(sub) -> None:
    """Add this module's commands and their options to the parser's subcommands."""
    p = sub.add_parser("batch", help="one task per mesh over a directory or manifest, locally or on Dask",
                       description="Run --task on every mesh of DIR (files with a supported extension) or of a "
                                   "MANIFEST (one path per line); write NAME.TASK.json/.npz per mesh and "
                                   "summary.csv/.json to --out. A re-run skips complete results (resumes).")
    p.add_argument("input", help="directory of meshes, or a manifest file")
    p.add_argument("--task", choices=["analyze", "jnd", "quantize"], required=True, help="what to run on each mesh")
    p.add_argument("--out", required=True, help="results directory")
    p.add_argument("--json", action="store_true", help="print the summary rows as one JSON object on stdout")
    e = p.add_argument_group("engine (default: a local process pool)")
    e.add_argument("--workers", type=int, help="local worker processes (default: one per core; 1: in this process)")
    e.add_argument("--threads", type=int, help="OpenMP threads per worker (default: cores / workers; Dask: 1)")
    x = e.add_mutually_exclusive_group()
    x.add_argument("--dask", choices=["local"], help="run on a Dask LocalCluster of --workers processes")
    x.add_argument("--scheduler", help="run on the Dask scheduler at this address (tcp://host:port)")
    add_scene_options(p, model=True)
    add_bit_options(p)
    p.set_defaults(func=run_batch, extras=lambda a: [("dask", "batch --dask" if a.dask else "batch --scheduler")]
                   if a.dask or a.scheduler else [])
