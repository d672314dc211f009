"""Fig. 10a and 10c (with Figs. 11-12): the optimal quantization level of Lion, Rabbit and Feline, and how
it moves with resolution, viewing distance and light energy (paper §5.2). Each row prints the paper's level
beside jndmesh's, under the paper's conditions: the default display (1600x1200, 20", 300 cd/m²), viewer at
50 cm (far: 100 cm), the front directional light (low light: energy 0.25)."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence

import numpy as np

import jndmesh
from jndmesh.quantization import level_visibility, quantization_grid, select_quantization

from . import paper

#: (row, paper's level, mesh, viewer distance in cm, light energy).
ROWS = [
    ("lion", 10, "lion_vase_2502", None, None),
    ("rabbit", 11, "bunny_35947", None, None),
    ("feline", 12, "feline_49864", None, None),
    ("feline, 1/4 of the faces", 9, "feline_49864/4", None, None),
    ("feline, 1/10 of the faces", 9, "feline_49864/10", None, None),
    ("feline, far (viewer at 100 cm)", 11, "feline_49864", 100.0, None),
    ("feline, low light (energy 0.25)", 11, "feline_49864", None, 0.25),
]


@dataclass
class Row:
    label: str
    paper: int
    bits: Optional[int]
    scores: Dict[int, float]
    seconds: float


def level(name: str, reading: paper.Reading = paper.DEFAULT, distance_cm=None, energy=None) -> Row:
    t = time.perf_counter()
    q = select_quantization(paper.mesh(name), reading.scene(distance_cm, energy), **reading.kwargs())
    return Row(name, -1, q.bits, dict(sorted(q.scores.items())), time.perf_counter() - t)


def rows(reading: paper.Reading = paper.DEFAULT, which: Optional[Sequence[str]] = None) -> List[Row]:
    out = []
    for label, published, name, distance, energy in ROWS:
        if which is not None and label not in which:
            continue
        r = level(name, reading, distance, energy)
        r.label, r.paper = label, published
        out.append(r)
    return out


def score_curve(name: str, bits: Sequence[int], reading: paper.Reading = paper.DEFAULT, distance_cm=None,
                energy=None) -> Dict[int, float]:
    """S at every level of ``bits`` (to check that S falls as bits grow)."""
    m = paper.mesh(name)
    grid = quantization_grid(m)
    scene = reading.scene(distance_cm, energy)
    return {b: level_visibility([m], grid, b, scene, reading.settings())[0] for b in bits}


def concentration(name: str, bits: int, reading: paper.Reading = paper.DEFAULT, distance_cm=None, energy=None):
    """How many vertices carry half of S² at ``bits``, and the share of the top 1 % (Eq. 19's outlier
    sensitivity)."""
    m = paper.mesh(name)
    grid = quantization_grid(m)
    _, theta = level_visibility([m], grid, bits, reading.scene(distance_cm, energy), reading.settings())
    th2 = np.sort(np.concatenate(theta) ** 2)[::-1]
    c = np.cumsum(th2) / th2.sum()
    return int(np.searchsorted(c, 0.5) + 1), float(c[max(1, th2.size // 100) - 1]), th2.size


def table(results: List[Row]) -> str:
    lines = ["| row | paper | jndmesh | S at the levels tried |", "|---|---|---|---|"]
    for r in results:
        s = ", ".join(f"{b}: {v:.3g}" for b, v in r.scores.items())
        lines.append(f"| {r.label} | {r.paper} | {r.bits} | {s} |")
    return "\n".join(lines)


def main() -> str:
    res = rows()
    return table(res)


def curves() -> str:
    """S at every level from 6 to 16 bits on every row (Eq. 19 must fall as bits grow), and how many
    vertices carry half of S² at the optimum."""
    lines = ["| row | S from 6 to 16 bits | falls at every level | vertices carrying half of S² at the optimum (of all) | "
             "top 1 % share of S² |", "|---|---|---|---|---|"]
    for label, _, name, distance, energy in ROWS:
        c = score_curve(name, range(6, 17), paper.DEFAULT, distance, energy)
        vals = list(c.values())
        best = min(b for b, v in c.items() if v <= 1.0)
        half, top, n = concentration(name, best, paper.DEFAULT, distance, energy)
        lines.append(f"| {label} | " + ", ".join(f"{v:.3g}" for v in vals) + f" | {all(a > b for a, b in zip(vals, vals[1:]))} | "
                     f"{half} (of {n}) at {best} bits | {top:.2f} |")
    return "\n".join(lines)


if __name__ == "__main__":
    print(main())
