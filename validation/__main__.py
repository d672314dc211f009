"""``python -m validation [--quick] [--out docs/validation.md]``: every reproduction, one Markdown page."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import jndmesh

from . import ablation, fig9_noise, fig10_quantization, fig13_subdivision, paper


def main() -> None:
    ap = argparse.ArgumentParser(prog="python -m validation", description=__doc__)
    ap.add_argument("--out", default=str(paper.REPO / "docs" / "validation.md"))
    ap.add_argument("--quick", action="store_true", help="Fig. 10 and the scene-light ablation rows only")
    args = ap.parse_args()
    if not paper.available():
        raise SystemExit(f"the shared meshes are not in {paper.mesh_dir()} (set JNDMESH_MESHES)")
    t0 = time.perf_counter()
    parts = [f"# Agreement with the paper's published results\n\nMade by `python -m validation` (jndmesh "
             f"{jndmesh.__version__}, {jndmesh._core.num_threads()} threads). What each reading is, and why the "
             "defaults are what they are: docs/model.md, \"Agreement with the paper\".\n"]
    sections = [("Fig. 10a / 10c: optimal quantization level (bits per coordinate), defaults", fig10_quantization.main),
                ("Fig. 10: S by level, and how concentrated it is (defaults)", fig10_quantization.curves)]
    readings = paper.ABLATION if not args.quick else [r for r in paper.ABLATION if r.lights is None]
    sections.append(("Ablation: each reading changed alone (Fig. 10 rows)", lambda: ablation.table(ablation.run(readings))))
    if not args.quick:
        sections.append(("Fig. 9 / Table 1: JND-modulated noise", fig9_noise.main))
        sections.append(("Fig. 13: adaptive subdivision of Bimba", fig13_subdivision.main))
    for title, fn in sections:
        t = time.perf_counter()
        body = fn()
        parts.append(f"## {title}\n\n{body}\n\n({time.perf_counter() - t:.0f} s)\n")
        print(parts[-1], flush=True)
    Path(args.out).write_text("\n".join(parts))
    print(f"wrote {args.out} in {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
