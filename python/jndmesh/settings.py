"""One value for every setting of the JND profile (paper §5.1, MODEL_NOTES §7), read from C++.

    s = jndmesh.JndSettings(tau=0.9, lights=jndmesh.GrazingBandLights())
    jndmesh.jnd(mesh, scene, settings=s)
    jndmesh.select_quantization(mesh, scene, settings=s)

A setting travels as this one object through ``jnd``, ``visibility``, noise, quantization, Draco,
simplification, batch and the CLI, so that none is retyped (and none dropped) on the way. Every function
taking ``settings`` also takes its fields as keyword conveniences (``tau=...``): a keyword given (not
None) replaces the field of ``settings``, or of the function's own default settings. The defaults are
C++'s (``jndmesh::JndSettings``); C++ checks the values (``jndmesh::validate``), once.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Optional

from . import _core
from .lights import GrazingBandLights, HemisphereLights, LightSet, light_set_from_dict

_D = _core.jnd_defaults


@dataclass(frozen=True)
class JndSettings:
    """The JND profile's settings. ``tau``: the detection probability the threshold reaches.
    ``dark_faces``: "count" (the paper's model) or "ignore" faces fully unlit before the move.
    ``unseen_faces``: "count" (every face visible, an interactive viewer) or "ignore" the faces the
    scene's camera sees from behind or edge-on (a fixed view; docs/model.md, "Agreement with the paper").
    ``lights``: None (the scene's light), or a GrazingBandLights / HemisphereLights set for the
    light-independent threshold. ``search``: "fast" or "reference" (the same thresholds, to rounding).
    ``scan_start``, ``scan_end`` (relative to the bounding-box diagonal) and ``bisection_tolerance``
    (relative bracket width): the search grid of MODEL_NOTES §7; the threshold is defined on it."""

    tau: float = _D["tau"]
    dark_faces: str = _D["dark_faces"]
    unseen_faces: str = _D["unseen_faces"]
    lights: Optional[LightSet] = light_set_from_dict(_D["lights"])
    search: str = _D["search"]
    scan_start: float = _D["scan_start"]
    scan_end: float = _D["scan_end"]
    bisection_tolerance: float = _D["bisection_tolerance"]

    def __post_init__(self):
        if self.lights is not None and not isinstance(self.lights, (GrazingBandLights, HemisphereLights)):
            raise _core.InputError(f"lights must be None, GrazingBandLights or HemisphereLights, got {self.lights!r}")

    def to_dict(self) -> dict:
        """Plain data, as the compiled functions take it (and as batch records it)."""
        d = dataclasses.asdict(self)
        d["lights"] = None if self.lights is None else self.lights.to_dict()
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "JndSettings":
        return cls(**{**d, "lights": light_set_from_dict(d.get("lights"))})

    def replace(self, **changes) -> "JndSettings":
        """A copy with the given fields replaced; a None value keeps the field (a keyword convenience
        left out), and ``lights="scene"`` selects the scene's own light."""
        given = {k: v for k, v in changes.items() if v is not None}
        if not given:
            return self
        if isinstance(given.get("lights"), str) and given["lights"] == "scene":
            given["lights"] = None
        return dataclasses.replace(self, **given)

    def check(self) -> "JndSettings":
        """Self, after C++ has checked every value (InputError naming the first out of range)."""
        _core.check_jnd_settings(self.to_dict())
        return self


def known_settings(conveniences: dict) -> dict:
    """The keyword conveniences a function got, each a field of JndSettings (InputError naming another)."""
    names = {f.name for f in dataclasses.fields(JndSettings)}
    for k in conveniences:
        if k not in names:
            raise _core.InputError(f"unknown setting {k!r} (JndSettings has {', '.join(sorted(names))})")
    return conveniences


def resolve(settings: Optional[JndSettings], default: JndSettings, **conveniences) -> JndSettings:
    """The settings a function runs with: ``settings`` (or the function's ``default``), with the keyword
    conveniences that were given replacing their fields (each a field of JndSettings); checked."""
    known_settings(conveniences)
    if settings is None:
        settings = default
    elif not isinstance(settings, JndSettings):
        raise _core.InputError(f"settings must be a jndmesh.JndSettings, got {settings!r}")
    return settings.replace(**conveniences).check()


__all__ = ["JndSettings", "known_settings", "resolve"]
