"""Fig. 13: perceptually adaptive subdivision (Eq. 20) of Bimba from about 3.5k vertices; the paper's
converges at about 30k vertices, and at a larger viewing distance at fewer (its Fig. 13b: 10k). Bimba at
3.5k is bimba_8857 decimated to 7,000 faces (OpenMesh's quadric decimater)."""

from __future__ import annotations

import time
from typing import Dict

import jndmesh
from jndmesh import adaptive_subdivide

from . import paper

#: Face budget: far above the paper's result, so that a run that does not converge shows it.
BUDGET = 3_000_000


def start_mesh() -> jndmesh.Mesh:
    base = paper.mesh("bimba_8857")
    return jndmesh.quadric_decimate(base, 2 * paper.FIG13["start"])


def row(distance_cm=None, **kw) -> Dict[str, object]:
    m = start_mesh()
    t = time.perf_counter()
    r = adaptive_subdivide(m, paper.DEFAULT.scene(distance_cm), max_faces=BUDGET, **kw)
    return {"start": m.n_vertices, "vertices": r.mesh.n_vertices, "rounds": r.rounds, "faces_per_round": r.faces_per_round,
            "budget_reached": bool(r.budget_reached), "selected": r.selected_faces, "seconds": time.perf_counter() - t}


def table(results: Dict[str, Dict[str, object]]) -> str:
    lines = ["| setting | start (vertices) | paper | jndmesh (vertices) | faces after each round | stopped by |",
             "|---|---|---|---|---|---|"]
    for k, r in results.items():
        paper_value = {"viewer at 50 cm": "~30k", "viewer at 100 cm": "fewer (Fig. 13b: 10k)"}.get(k, "")
        why = "the budget" if r["budget_reached"] else ("no visible face left" if r["selected"] == 0 else "max_rounds")
        lines.append(f"| {k} | {r['start']} | {paper_value} | {r['vertices']} | "
                     f"{', '.join(str(x) for x in r['faces_per_round'])} | {why} |")
    return "\n".join(lines)


def main() -> str:
    return table({"viewer at 50 cm": row(), "viewer at 100 cm": row(100.0),
                  "viewer at 50 cm, unseen faces refined too": row(unseen_faces="count"),
                  "viewer at 50 cm, no pixel stop (Eq. 20 alone)": row(min_pixels=0.0)})


if __name__ == "__main__":
    print(main())
