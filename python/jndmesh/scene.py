"""Viewing conditions and model parameters as small dataclasses.

Every default is read from the C++ structs (``jndmesh._core.scene_defaults()``) and every check is
the C++ ``validate``: this module adds keyword construction, readable reprs and saving a study's
setup to JSON or TOML, not a second copy of the model's constants.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional, Union

import numpy as np

from . import _core
from ._files import atomic_write

_D = _core.scene_defaults()


def _check(section: str, values: dict) -> None:
    """Validate one section with the C++ validator (the other sections take their defaults)."""
    _core.validate_scene({section: values})


def _vec3(value, what: str) -> tuple:
    # Numbers only: 'abc' raised ValueError, (0, 0, '1') and True passed as numbers.
    if isinstance(value, (str, bytes)) or not hasattr(value, "__iter__"):
        raise _core.InputError(f"{what} must be 3 numbers, got {value!r}")
    items = list(value)
    if any(isinstance(x, (bool, np.bool_, str, bytes)) for x in items):
        raise _core.InputError(f"{what} must be 3 numbers, got {value!r}")
    try:
        v = tuple(float(x) for x in items)
    except (TypeError, ValueError, OverflowError):
        raise _core.InputError(f"{what} must be 3 numbers, got {value!r}") from None
    if len(v) != 3:
        raise _core.InputError(f"{what} must have 3 components, got {len(v)}")
    return v


class _Section:
    _section = ""

    def __post_init__(self):
        _check(self._section, self.to_dict())

    def to_dict(self) -> dict:
        return {f.name: _plain(getattr(self, f.name)) for f in dataclasses.fields(self)}


@dataclass
class Display(_Section):
    """The monitor: resolution (px), diagonal (inches), peak and black luminance (cd/m²).

    black_scaling: "with_light" (default) shows the black as ``black_luminance`` times the light's effective
    energy E, a fixed fraction of the lit scene, so that a face's contrast does not depend on E (as the
    paper's Eq. 1 does not) and the energy acts through the CSF's global luminance; "fixed" keeps
    ``black_luminance`` cd/m² under every light, a physical display black (MODEL_NOTES §1). docs/model.md,
    "Agreement with the paper", decision 6."""

    width_px: int = _D["display"]["width_px"]
    height_px: int = _D["display"]["height_px"]
    diagonal_in: float = _D["display"]["diagonal_in"]
    peak_luminance: float = _D["display"]["peak_luminance"]
    black_luminance: float = _D["display"]["black_luminance"]
    black_scaling: str = _D["display"]["black_scaling"]
    _section = "display"


@dataclass
class Viewer(_Section):
    """The observer: eye-to-display distance (cm)."""

    distance_cm: float = _D["viewer"]["distance_cm"]
    _section = "viewer"


@dataclass
class Camera(_Section):
    """The virtual camera. ``position=None`` fits it to the mesh (MODEL_NOTES §3);
    ``viewport_height_px=None`` uses the display height."""

    position: Optional[tuple] = None
    fov_deg: float = _D["camera"]["fov_deg"]
    viewport_height_px: Optional[int] = None
    _section = "camera"

    def __post_init__(self):
        if self.position is not None:
            self.position = _vec3(self.position, "camera position")
        super().__post_init__()

    def fit(self, mesh) -> "Camera":
        """This camera placed as MODEL_NOTES §3 fits it to ``mesh``: on the +z axis of the
        bounding-box centre at one diagonal from it, looking along -z (computed by the C++ core)."""
        position = _core.view_geometry(mesh, {"camera": {**self.to_dict(), "position": None}})["camera_position"]
        return dataclasses.replace(self, position=tuple(position))


@dataclass
class DirectionalLight(_Section):
    """A directional light; ``direction`` points from the surface towards the light (normalized)."""

    direction: tuple = tuple(_D["light"]["direction"])
    energy: float = _D["light"]["energy"]
    _section = "light"

    def __post_init__(self):
        d = _vec3(self.direction, "light direction")
        n = math.sqrt(sum(x * x for x in d))
        if not math.isfinite(n) or n == 0:
            raise _core.InputError(f"light direction must be a non-zero finite vector, got {self.direction!r}")
        self.direction = tuple(x / n for x in d)
        super().__post_init__()

    def to_dict(self) -> dict:
        return {"type": "directional", "direction": _plain(list(self.direction)), "energy": _plain(self.energy)}


@dataclass
class PointLight(_Section):
    """A point light at ``position``; its effective energy is energy · (D / d)², capped at 1."""

    position: tuple = tuple(_core.point_light_defaults()["position"])
    energy: float = _core.point_light_defaults()["energy"]
    _section = "light"

    def __post_init__(self):
        self.position = _vec3(self.position, "point light position")
        super().__post_init__()

    def to_dict(self) -> dict:
        return {"type": "point", "position": _plain(list(self.position)), "energy": _plain(self.energy)}


def _params(name: str, section: str, doc: str):
    """A dataclass of model constants whose fields and defaults are the C++ struct's."""
    defaults = _D[section]
    cls = dataclasses.make_dataclass(
        name,
        [(k, type(v), field(default=v)) for k, v in defaults.items()],
        bases=(_Section,),
        namespace={"_section": section, "__doc__": doc},
    )
    cls.__module__ = __name__
    return cls


BartenCSF = _params("BartenCSF", "csf", "Barten's CSF as fitted by the paper (Eq. 9).")
Masking = _params("Masking", "masking", "Contrast masking with regularity (Eq. 13); log_base 'e' or '10'; "
                  "the slope range [gamma, 1 - delta] must be positive; min_regularity (default 0) holds s(r) "
                  "at s(min_regularity) below it (docs/model.md, decision 4).")
Psychometric = _params("Psychometric", "psychometric", "Detection probability exponent (Eq. 15).")
SakrisonCSF = _params("SakrisonCSF", "flat_csf", "The flat-shaded predecessor's CSF (MODEL_NOTES §8).")
DalyMasking = _params("DalyMasking", "flat_masking", "The flat-shaded predecessor's masking (MODEL_NOTES §8).")

Light = Union[DirectionalLight, PointLight]
_SECTIONS = {
    "display": Display,
    "viewer": Viewer,
    "camera": Camera,
    "csf": BartenCSF,
    "masking": Masking,
    "psychometric": Psychometric,
    "flat_csf": SakrisonCSF,
    "flat_masking": DalyMasking,
}


@dataclass
class Scene:
    """Everything the model needs besides the mesh (defaults: the paper's experiments).

    shading: "smooth" (default), "flat" (the predecessor's per-edge model) or "cell" (``cell_bands``
    bands); method: "exact" (default) or "gnomonic" (the paper's Eq. 3-4).
    """

    display: Display = field(default_factory=Display)
    viewer: Viewer = field(default_factory=Viewer)
    camera: Camera = field(default_factory=Camera)
    light: Any = field(default_factory=DirectionalLight)
    shading: str = _D["shading"]
    cell_bands: int = _D["cell_bands"]
    method: str = _D["method"]
    f_min: float = _D["f_min"]
    regularity_frequency: float = _D["regularity_frequency"]
    csf: Any = field(default_factory=BartenCSF)
    masking: Any = field(default_factory=Masking)
    psychometric: Any = field(default_factory=Psychometric)
    flat_csf: Any = field(default_factory=SakrisonCSF)
    flat_masking: Any = field(default_factory=DalyMasking)

    def __post_init__(self):
        _core.validate_scene(self.to_dict())

    def to_dict(self) -> dict:
        """A plain dict (JSON/TOML-ready; None values are kept)."""
        out = {}
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            out[f.name] = v.to_dict() if hasattr(v, "to_dict") else v
        return out

    @classmethod
    def from_dict(cls, d: dict) -> "Scene":
        """Build from a (possibly partial) dict, as written by to_dict or a study file."""
        if not isinstance(d, dict):
            raise _core.InputError(f"a scene must be a table (a dict) of sections, got {type(d).__name__}")
        full = _core.validate_scene(dict(d))  # defaults filled in, unknown keys rejected
        kw = {}
        for name, value in full.items():
            if name in _SECTIONS:
                kw[name] = _SECTIONS[name](**value)
            elif name == "light":
                value = dict(value)
                kind = value.pop("type")
                kw[name] = DirectionalLight(**value) if kind == "directional" else PointLight(**value)
            else:
                kw[name] = value
        return cls(**kw)

    # ---- files ------------------------------------------------------------------------------

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2)

    @classmethod
    def from_json(cls, text: str) -> "Scene":
        return cls.from_dict(json.loads(text))

    def to_toml(self) -> str:
        import tomli_w

        return tomli_w.dumps(_drop_none(self.to_dict()))

    @classmethod
    def from_toml(cls, text: str) -> "Scene":
        try:
            import tomllib
        except ModuleNotFoundError:  # Python < 3.11
            import tomli as tomllib
        return cls.from_dict(tomllib.loads(text))

    def save(self, path: Union[str, os.PathLike]) -> None:
        """Write the scene to a .json or .toml file (atomically)."""
        path = Path(path)
        text = {".json": self.to_json, ".toml": self.to_toml}.get(path.suffix.lower())
        if text is None:
            raise _core.MeshIOError(f"'{path}': scene files are .json or .toml")
        data = text()
        atomic_write(path, lambda tmp: tmp.write_text(data), parents=False)

    @classmethod
    def load(cls, path: Union[str, os.PathLike]) -> "Scene":
        """Read a scene from a .json or .toml file."""
        path = Path(path)
        suffix = path.suffix.lower()
        if suffix not in (".json", ".toml"):
            raise _core.MeshIOError(f"'{path}': scene files are .json or .toml")
        try:
            if path.exists() and not path.is_file():  # a FIFO or device would block or never end
                raise _core.MeshIOError(f"'{path}': not a regular file (a directory, device, FIFO or socket)")
            text = path.read_text()
        except OSError as exc:
            raise _core.MeshIOError(f"'{path}': {exc.strerror or exc}") from exc
        try:
            return cls.from_json(text) if suffix == ".json" else cls.from_toml(text)
        except RecursionError:  # nested thousands deep
            raise _core.MeshIOError(f"'{path}': not a valid scene file: nested too deeply") from None
        except ValueError as exc:
            if isinstance(exc, _core.Error):
                if isinstance(exc, _core.InputError) and "a scene must be a table" in str(exc):
                    raise _core.MeshIOError(f"'{path}': not a valid scene file: {exc}") from None
                raise
            raise _core.MeshIOError(f"'{path}': not a valid scene file: {exc}") from exc


def _drop_none(d):
    if isinstance(d, dict):
        return {k: _drop_none(v) for k, v in d.items() if v is not None}
    return d


def _plain(x):
    """A numpy scalar (or a sequence of them) as the Python number it holds: Scene.to_json and to_toml
    failed on np.float32(50) and np.int64(800)."""
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.floating):
        return float(x)
    if isinstance(x, (tuple, list, np.ndarray)):
        return [_plain(v) for v in x]
    return x


#: What every function taking a scene accepts: a Scene, a dict as ``Scene.to_dict()`` gives, or None
#: (the paper's setup).
SceneLike = Optional[Union[Scene, dict]]


def as_scene_dict(scene: SceneLike) -> Optional[dict]:
    """What the compiled functions take: None (defaults), or a dict."""
    if scene is None:
        return None
    if isinstance(scene, Scene):
        return scene.to_dict()
    if isinstance(scene, dict):
        return scene
    raise _core.InputError(f"scene must be a jndmesh.Scene or a dict, got {type(scene).__name__}")
