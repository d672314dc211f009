"""The paper's published results and conditions, the meshes that stand for its models, and the
readings of the text that the ablation varies (docs/model.md, "Agreement with the paper")."""

from __future__ import annotations

import dataclasses
import math
import os
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Optional

import jndmesh
from jndmesh import GrazingBandLights, HemisphereLights

REPO = Path(__file__).resolve().parents[1]

#: Fig. 10a / 10c and Fig. 11-12: optimal quantization levels (bits per coordinate).
LEVELS = {"lion": 10, "rabbit": 11, "feline": 12, "feline, low resolution": 9, "feline, far": 11, "feline, low light": 11}
#: Table 1: beta_jnd, directional / point light.
BETA_JND = {"lion": (0.87, 0.81), "bimba": (0.91, 0.89), "horse": (1.16, 0.97), "dino": (1.17, 1.11), "venus": (1.09, 1.05)}
#: Fig. 9: the top of its MRMS axis (every bar of JND-modulated noise at visibility lies below it).
FIG9_MRMS_TOP = 1e-3
#: Fig. 13: Bimba from 3.5k vertices converges at about 30k.
FIG13 = {"start": 3500, "converged": 30000}

#: The shared meshes standing for the paper's models.
MODELS = {"lion": "lion_vase_2502", "rabbit": "bunny_35947", "feline": "feline_49864", "bimba": "bimba_8857",
          "horse": "horse_48485", "dino": "dinosaur_14070", "venus": "venus_50002"}


def mesh_dir() -> Path:
    return Path(os.environ.get("JNDMESH_MESHES", REPO.parent / "shared" / "meshes"))


@lru_cache(maxsize=None)
def mesh(name: str) -> jndmesh.Mesh:
    """A shared mesh by file stem, its faces turned outwards; ``STEM/k``: quadric-decimated to 1/k of its
    faces (the paper's lower resolutions; OpenMesh's decimater, deterministic); ``STEM@loopK``:
    Loop-subdivided K times (libigl), a finer version of the same shape."""
    if "@loop" in name:
        stem, k = name.split("@loop")
        import igl
        import numpy as np

        base = mesh(stem)
        V, F = np.asarray(base.vertices, dtype=np.float64), np.asarray(base.faces, dtype=np.int64)
        for _ in range(int(k)):
            V, F = igl.loop(V, F)
        return jndmesh.Mesh(V, F)
    if "/" in name:
        stem, k = name.split("/")
        base = mesh(stem)
        return jndmesh.quadric_decimate(base, base.n_faces // int(k))
    # bunny_35947 and horse_48485 are wound inwards as shared (LICENSES.md); the paper's renderings show
    # their outside, which is what the scene's light and camera must see (jndmesh.orientation).
    return jndmesh.orient_outward(jndmesh.Mesh.load(mesh_dir() / f"{name}.ply"))


def available() -> bool:
    return all((mesh_dir() / f"{m}.ply").is_file() for m in MODELS.values())


@dataclass(frozen=True)
class Reading:
    """One reading of the paper, as the settings that carry it. ``None`` keeps the library default."""

    label: str = "default"
    black_luminance: Optional[float] = None  # cd/m²
    black_scaling: Optional[str] = None      # Display.black_scaling: "with_light" or "fixed"
    lights: Optional[str] = None             # None: the scene's light; "band64", "hemisphere64", "band256"
    unseen_faces: Optional[str] = None       # "count" or "ignore" (None: the application's default)
    dark_faces: str = "count"
    log_base: Optional[str] = None           # "e" or "10"
    method: Optional[str] = None             # Scene.method: "exact" or "gnomonic" (frequency and contrast, §3-4.1)
    scan_start: Optional[float] = None       # the threshold search's first point, relative to D (MODEL_NOTES §7)
    min_regularity: Optional[float] = None   # Masking.min_regularity: s(r) held below it (0: the Weibull to r = 0)
    # Readings no library setting carries (validation/fig10_quantization.custom_level computes them):
    jnd_direction: str = "displacement"      # Eq. 18's jnd(v_i): along each vertex's displacement, or "normal"
    grid: str = "cube"                       # the bounding cube, 2^b - 1 steps; or "axes" (each axis its own range)
    csf_luminance: str = "peak"              # the CSF's l: peak luminance x E; or "mean", the rendered mean
    saturated: str = "count"                 # vertices at the 0.1 D cap in S; or "drop" (theta = 0)

    @property
    def custom(self) -> bool:
        """Whether the reading needs validation's own level search (a setting the library does not have)."""
        return (self.jnd_direction, self.grid, self.csf_luminance, self.saturated) != ("displacement", "cube", "peak", "count")

    def scene(self, distance_cm: Optional[float] = None, energy: Optional[float] = None) -> jndmesh.Scene:
        d = jndmesh.Scene().to_dict()
        if self.black_luminance is not None:
            d["display"]["black_luminance"] = self.black_luminance
        if self.black_scaling is not None:
            d["display"]["black_scaling"] = self.black_scaling
        if distance_cm is not None:
            d["viewer"]["distance_cm"] = distance_cm
        if energy is not None:
            d["light"]["energy"] = energy
        if self.log_base is not None:
            d["masking"]["log_base"] = self.log_base
        if self.method is not None:
            d["method"] = self.method
        if self.min_regularity is not None:
            d["masking"]["min_regularity"] = self.min_regularity
        return jndmesh.Scene.from_dict(d)

    def light_set(self):
        if self.lights is None:
            return None
        kind, n = self.lights.rstrip("0123456789"), int(self.lights[len(self.lights.rstrip("0123456789")):])
        return GrazingBandLights(n=n) if kind == "band" else HemisphereLights(n=n)

    def kwargs(self) -> dict:
        """select_quantization / visibility keyword arguments (unseen_faces, scan_start only when set)."""
        kw = {"lights": self.light_set(), "dark_faces": self.dark_faces}
        if self.unseen_faces is not None:
            kw["unseen_faces"] = self.unseen_faces
        if self.scan_start is not None:
            kw["scan_start"] = self.scan_start
        return kw

    def settings(self) -> jndmesh.JndSettings:
        """The quantization search's JND settings under this reading."""
        from jndmesh.quantization import DEFAULT_SETTINGS

        extra = {} if self.scan_start is None else {"scan_start": self.scan_start}
        return DEFAULT_SETTINGS.replace(lights=self.light_set() or "scene", dark_faces=self.dark_faces,
                                        unseen_faces=self.unseen_faces, **extra)

    def replace(self, **kw) -> "Reading":
        return dataclasses.replace(self, **kw)


DEFAULT = Reading()
#: Each departs from the default in one setting (the ablation), except "v0.1", the defaults before.
ABLATION = [
    DEFAULT,
    Reading("black 0.3 cd/m² (MODEL_NOTES §1)", black_luminance=0.3),
    Reading("black 0 (the paper's Eq. 1)", black_luminance=0.0),
    Reading("black fixed in cd/m² whatever the light (MODEL_NOTES §1)", black_scaling="fixed"),
    Reading("unseen faces counted (MODEL_NOTES §1)", unseen_faces="count"),
    Reading("dark faces ignored", dark_faces="ignore"),
    Reading("log base 10", log_base="10"),
    Reading("JND along the normal in ϑ (Eq. 18's jnd(v_i))", jnd_direction="normal"),
    Reading("vertices at the 0.1 D cap left out of S", saturated="drop"),
    Reading("search from 1e-4 D (MODEL_NOTES: 1e-6 D)", scan_start=1e-4),
    Reading("per-axis grid (each axis its own range)", grid="axes"),
    Reading("CSF at the rendered mean luminance", csf_luminance="mean"),
    Reading("gnomonic method (§3-4.1)", method="gnomonic"),
    Reading("s(r) held at Fig. 8's most regular stimulus (r >= e^-10)", min_regularity=math.exp(-10)),
    Reading("64 band lights", lights="band64"),
    Reading("64 hemisphere lights", lights="hemisphere64"),
    Reading("v0.1 settings (64 band lights, unseen counted, black 0.3 fixed)", lights="band64", unseen_faces="count",
            black_luminance=0.3, black_scaling="fixed"),
]
