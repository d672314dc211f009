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
from jndmesh import jnd_many, minkowski_score
from jndmesh.quantization import (QuantizationGrid, displacement_directions, level_visibility, quantization_grid,
                                  select_quantization)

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
    # Not a row of the paper: the shared Lion (2,502 vertices) at the resolution of its Rabbit and Feline
    # (Loop-subdivided twice: 40,002), the paper's Lion being of a resolution the text does not state.
    ("lion, Loop-subdivided to 40k vertices", 10, "lion_vase_2502@loop2", None, None),
]

#: The other shared meshes, not rows of Fig. 10: S must fall as bits grow on every mesh tried (issue #19).
OTHER_MESHES = ["spot_2930", "bunny_3301", "bimba_2502", "bimba_8857", "dinosaur_14070", "horse_48485",
                "venus_50002", "igea_134345"]


@dataclass
class Row:
    label: str
    paper: int
    bits: Optional[int]
    scores: Dict[int, float]
    seconds: float


def level(name: str, reading: paper.Reading = paper.DEFAULT, distance_cm=None, energy=None) -> Row:
    t = time.perf_counter()
    if reading.custom:
        bits, scores = custom_level(paper.mesh(name), reading, distance_cm, energy)
        return Row(name, -1, bits, scores, time.perf_counter() - t)
    q = select_quantization(paper.mesh(name), reading.scene(distance_cm, energy), **reading.kwargs())
    return Row(name, -1, q.bits, dict(sorted(q.scores.items())), time.perf_counter() - t)


class AxisGrid(QuantizationGrid):
    """Each axis its own range (the bounding box's, 2^b - 1 steps), as KHR_mesh_quantization's per-axis
    scale allows; Draco's and select_quantization's grid is the bounding cube."""

    def __init__(self, mesh):
        V = np.asarray(mesh.vertices, dtype=np.float64)
        super().__init__(V.min(axis=0), float(np.ptp(V, axis=0).max()))
        object.__setattr__(self, "sides", np.maximum(np.ptp(V, axis=0), 1e-300))

    def quantize(self, vertices, bits):
        V = np.asarray(vertices, dtype=np.float64)
        step = self.sides / float((1 << bits) - 1)
        return self.origin + np.floor((V - self.origin) / step + 0.5) * step


def at_mean_luminance(mesh, scene):
    """``scene`` with the CSF's luminance (Eq. 9's l, peak luminance x E) at the rendered mean instead:
    the mean displayed luminance of the faces the camera sees, weighted by their projected area. Peak and
    black are scaled together, so that the contrasts (which read black / peak, or black / (peak E) with the
    black fixed) are unchanged."""
    a = jndmesh.analyze(mesh, scene)
    V, F = np.asarray(mesh.vertices, dtype=np.float64), np.asarray(mesh.faces)
    cam = np.asarray(jndmesh._core.view_geometry(mesh, scene.to_dict())["camera_position"])
    view = cam - V[F].mean(axis=1)
    cosine = np.einsum("ij,ij->i", np.asarray(mesh.face_normals), view / np.linalg.norm(view, axis=1)[:, None])
    w = np.asarray(mesh.face_areas) * np.maximum(cosine, 0.0)  # projected areas of the faces seen
    mean = float(np.sum(w * (np.asarray(a.luminance_max) + np.asarray(a.luminance_min)) / 2) / np.sum(w))
    d = scene.to_dict()
    k = mean / a.global_luminance
    d["display"]["peak_luminance"] *= k
    d["display"]["black_luminance"] *= k
    return jndmesh.Scene.from_dict(d)


def custom_level(mesh, reading: paper.Reading, distance_cm=None, energy=None, bits=range(6, 21)):
    """The lowest level with S <= 1 under a reading no library setting carries, by S at each level
    upwards (S falls with bits on every row: the curves table): Eq. 18's jnd(v_i) along the normal, the
    cap's vertices left out of S, a per-axis grid, or the CSF at the rendered mean luminance."""
    scene = reading.scene(distance_cm, energy)
    if reading.csf_luminance == "mean":
        scene = at_mean_luminance(mesh, scene)
    settings = reading.settings()
    grid = AxisGrid(mesh) if reading.grid == "axes" else quantization_grid(mesh)
    V = np.asarray(mesh.vertices, dtype=np.float64)
    along_normal = jnd_many(mesh, scene, settings=settings)[0] if reading.jnd_direction == "normal" else None
    scores: Dict[int, float] = {}
    for b in bits:
        u, mag, moved = displacement_directions(mesh, grid.quantize(V, b) - V)
        r = along_normal if along_normal is not None else jnd_many(mesh, scene, directions=[u], settings=settings)[0]
        theta = np.where(moved, mag / np.asarray(r.threshold), 0.0)
        if reading.saturated == "drop":
            theta[np.asarray(r.saturated, dtype=bool)] = 0.0
        scores[b] = minkowski_score(theta, 2.0)
        if scores[b] <= 1.0:
            return b, scores
    return None, scores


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
    """S at every level from 6 to 16 bits on every row and on the other shared meshes (Eq. 19 must fall as
    bits grow), and how many vertices carry half of S² at the optimum."""
    lines = ["| row | S from 6 to 16 bits | falls at every level | vertices carrying half of S² at the optimum (of all) | "
             "top 1 % share of S² |", "|---|---|---|---|---|"]
    others = [(f"{name} (not a row of Fig. 10)", None, name, None, None) for name in OTHER_MESHES]
    for label, _, name, distance, energy in ROWS + others:
        c = score_curve(name, range(6, 17), paper.DEFAULT, distance, energy)
        vals = list(c.values())
        best = min(b for b, v in c.items() if v <= 1.0)
        half, top, n = concentration(name, best, paper.DEFAULT, distance, energy)
        lines.append(f"| {label} | " + ", ".join(f"{v:.3g}" for v in vals) + f" | {all(a > b for a, b in zip(vals, vals[1:]))} | "
                     f"{half} (of {n}) at {best} bits | {top:.2f} |")
    return "\n".join(lines)


if __name__ == "__main__":
    print(main())
