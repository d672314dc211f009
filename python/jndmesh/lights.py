"""The light sets of the light-independent JND (paper §5.1, MODEL_NOTES §7): directional lights around
each vertex normal, whose minimum threshold is the light-independent one. The C++ counterpart is
``cpp/include/jndmesh/light_set.hpp``; the defaults below are read from it."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Union

from . import _core

_BAND = _core.light_set_defaults["band"]
_HEMISPHERE = _core.light_set_defaults["hemisphere"]


@dataclass(frozen=True)
class GrazingBandLights:
    """n directional lights in a near-grazing band around each vertex normal: polar angle in
    [lo, hi] x phi_max, stratified; golden-angle azimuths (MODEL_NOTES §7, the predecessor's practical
    choice). phi_max = pi/2 - the largest angle between the vertex normal and its two-ring's vertex
    normals, so the band never puts the terminator inside the two-ring. Where that angle is a right angle or
    more (the band around the normal is empty: a fold, a needle), the band is built the same way around the
    axis of the smallest cone holding those normals (``_core.band_axis``). Then ``refine`` lights around the
    best one (rotated about the band's axis by multiples of 2 pi / (n refine)) sharpen the minimum
    (``light_index`` n + k). docs/model.md, "Agreement with the paper", measures these choices."""

    n: int = _BAND["n"]
    lo: float = _BAND["lo"]
    hi: float = _BAND["hi"]
    refine: int = _BAND["refine"]

    def to_dict(self) -> dict:
        return {"type": "band", "n": self.n, "lo": self.lo, "hi": self.hi, "refine": self.refine}


@dataclass(frozen=True)
class HemisphereLights:
    """n directional lights on a stratified (spherical Fibonacci) hemisphere around each vertex normal."""

    n: int = _HEMISPHERE["n"]

    def to_dict(self) -> dict:
        return {"type": "hemisphere", "n": self.n}


#: A light set: the JND is then the minimum over its lights (their energy is the scene light's).
LightSet = Union[GrazingBandLights, HemisphereLights]


def light_set_from_dict(d) -> "LightSet | None":
    """The light set a ``to_dict()`` describes (None: the scene's light)."""
    if d is None:
        return None
    kind = {"band": GrazingBandLights, "hemisphere": HemisphereLights}.get(d.get("type"))
    if kind is None:
        raise _core.InputError(f"lights: type must be 'band' or 'hemisphere', got {d.get('type')!r}")
    return kind(**{k: v for k, v in d.items() if k != "type"})


__all__ = ["GrazingBandLights", "HemisphereLights", "LightSet", "light_set_from_dict"]
