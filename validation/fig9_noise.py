"""Fig. 9 and Table 1: JND-modulated noise (Eqs. 16-17) at beta = 1, its MRMS [CRS98] relative to the
bounding-box diagonal D (every bar of Fig. 9 lies below 1e-3), and the beta_jnd it implies: the beta at
which the model, looking as the paper's observers did (the scene's front light and camera, directional or
point), finds the noise at visibility (S = 1). The noise is modulated by the light-independent JND (64
grazing-band lights: the observers rotated the model, so no one light or view decides it); under the scene's
front light alone the unlit back half saturates at 0.1 D (the ablation's row)."""

from __future__ import annotations

from typing import Dict, Tuple

import numpy as np

import jndmesh
from jndmesh import GrazingBandLights, PointLight, inject_noise, mrms, visibility

from . import paper


def point_light_scene(mesh: jndmesh.Mesh, reading: paper.Reading = paper.DEFAULT) -> jndmesh.Scene:
    """The paper's "front point light whose energy decreases with the square of the distance": at the
    camera (one diagonal in front of the bounding-box centre), so E = energy (MODEL_NOTES §4)."""
    scene = reading.scene()
    camera = jndmesh.Camera().fit(mesh)
    scene.light = PointLight(position=camera.position, energy=1.0)
    return jndmesh.Scene.from_dict(scene.to_dict())


#: (row, the model of Table 1, mesh). The last is not the paper's: the shared Lion at the resolution of
#: the other models (Loop-subdivided twice, 40,002 vertices), as in Fig. 10's table.
ROWS = [(k, k, paper.MODELS[k]) for k in paper.BETA_JND] + [
    ("lion, Loop-subdivided to 40k vertices", "lion", "lion_vase_2502@loop2")]


def row(name: str, reading: paper.Reading = paper.DEFAULT, samples: int = 200_000, noise_lights=GrazingBandLights()):
    m = paper.mesh(name)
    noise = inject_noise(m, "jnd", beta=1.0, seed=0, lights=noise_lights)
    F = np.asarray(m.faces)
    out = {"mrms": mrms(m, (noise.vertices, F), samples=samples) / m.diagonal}
    # Vertices whose search saw no change up to the cap (0.1 D): the noise moves them by 0.1 D, a spike.
    # The MRMS with them left in place says how much of it they carry.
    capped = noise.saturated
    kept = np.array(noise.vertices)
    kept[capped] = np.asarray(m.vertices)[capped]
    out["saturated"] = int(capped.sum())
    out["mrms_unsaturated"] = mrms(m, (kept, F), samples=samples) / m.diagonal if capped.any() else out["mrms"]
    kw = reading.kwargs()
    kw.setdefault("unseen_faces", "ignore")  # the observers' view: the scene's camera
    for key, scene in (("directional", reading.scene()), ("point", point_light_scene(m, reading))):
        s = visibility(m, noise.vertices, scene, probabilities=False, **kw).score
        out[key] = 1.0 / s if s > 0 else float("inf")
    return out


def rows(which=None, reading: paper.Reading = paper.DEFAULT, samples: int = 200_000):
    return {label: (model, name, row(name, reading, samples)) for label, model, name in ROWS
            if which is None or label in which}


def table(results: Dict[str, Tuple[str, str, Dict[str, float]]]) -> str:
    lines = ["| model (mesh) | MRMS / D at beta = 1 (Fig. 9: < 1e-3) | vertices at the 0.1 D cap | MRMS / D, those left in place "
             "| beta_jnd directional: paper / jndmesh | point: paper / jndmesh |", "|---|---|---|---|---|---|"]
    for label, (model, name, r) in results.items():
        d, p = paper.BETA_JND[model]
        lines.append(f"| {label} ({name}) | {r['mrms']:.2e} | {r['saturated']} | {r['mrms_unsaturated']:.2e} | "
                     f"{d} / {r['directional']:.2f} | {p} / {r['point']:.2f} |")
    return "\n".join(lines)


def main() -> str:
    return table(rows())


if __name__ == "__main__":
    print(main())
