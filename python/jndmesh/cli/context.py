"""What every command shares (no module state): the ``CommandContext`` built once from the parsed
arguments (the input path and mesh, the scene, the JND settings), the output helpers, and the options
several commands take (the mesh and scene options, the JND settings' options, the bit range)."""

from __future__ import annotations

import argparse
import dataclasses
import functools
import json
import re
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import InputError, Mesh
from .._files import atomic_write
from ..data import sample_mesh_path
from ..lights import GrazingBandLights, HemisphereLights
from ..scene import DirectionalLight, PointLight, Scene, Viewer
from ..settings import JndSettings


@dataclass
class CommandContext:
    """One command's inputs, built once from its arguments: ``path`` (the mesh file, default the bundled
    sample), ``mesh`` and ``scene`` (read when first used), ``settings(default)`` (the JND settings: the
    command's default with its options over it), and the outputs (``emit``, ``save_mesh``, ``progress``)."""

    args: argparse.Namespace

    @functools.cached_property
    def path(self) -> Path:
        mesh = getattr(self.args, "mesh", None)
        return Path(mesh) if mesh else sample_mesh_path()

    @functools.cached_property
    def mesh(self) -> Mesh:
        from ..meshlike import as_mesh  # OBJ, OFF, PLY, STL, OM, and glTF / GLB

        mesh = as_mesh(self.path)
        if getattr(self.args, "orient_outward", False):
            from ..orientation import orient_outward

            mesh = orient_outward(mesh)
        return mesh

    @functools.cached_property
    def scene(self) -> Scene:
        return build_scene(self.args)

    def settings(self, default: JndSettings) -> JndSettings:
        return build_settings(self.args, default)

    def progress(self, label: str, unit: str = "vertex"):
        return progress_bar(self.args, label, unit)

    def emit(self, info: dict, lines: list[str]) -> int:
        """``info`` as one JSON object (--json), or ``lines`` for a person; exit status 0."""
        if self.args.json:
            print(json.dumps(info))
        else:
            for line in lines:
                print(line)
        return 0

    def save_mesh(self, path: str, vertices, faces) -> str:
        """Write a processed mesh (atomically); a path without extension gets the input's format."""
        p = Path(path)
        if not p.suffix:
            p = p.with_suffix(self.path.suffix or ".ply")
        Mesh(np.asarray(vertices), np.asarray(faces)).save(str(p))
        return str(p)


def save_npz(path: str, **arrays) -> None:
    def write(tmp: Path):
        with open(tmp, "wb") as f:
            np.savez(f, **{k: np.asarray(v) for k, v in arrays.items()})

    atomic_write(path, write)


def build_scene(args: argparse.Namespace) -> Scene:
    """The scene: --config, then the individual options over it."""
    scene = Scene.load(args.config) if getattr(args, "config", None) else Scene()
    if getattr(args, "distance_cm", None) is not None:
        scene.viewer = Viewer(distance_cm=args.distance_cm)
    display = {}
    if getattr(args, "display", None):
        m = re.fullmatch(r"(\d+)x(\d+)@([0-9.]+)(?:in)?", args.display)
        if not m:
            raise InputError(f"--display must look like 1600x1200@20in, got {args.display!r}")
        display.update(width_px=int(m[1]), height_px=int(m[2]), diagonal_in=float(m[3]))
    if getattr(args, "luminance", None) is not None:
        display["peak_luminance"] = args.luminance
    if display:
        scene.display = dataclasses.replace(scene.display, **display)
    light = scene.light
    if getattr(args, "light", None):
        kind, _, xyz = args.light.partition(":")
        try:
            v = tuple(float(x) for x in xyz.split(","))
        except ValueError:
            v = ()
        if kind not in ("dir", "point") or len(v) != 3:
            raise InputError(f"--light must be dir:x,y,z or point:x,y,z, got {args.light!r}")
        light = DirectionalLight(direction=v, energy=light.energy) if kind == "dir" else PointLight(position=v, energy=light.energy)
    if getattr(args, "energy", None) is not None:
        light = dataclasses.replace(light, energy=args.energy)
    scene.light = light
    if getattr(args, "fov", None) is not None:
        scene.camera = dataclasses.replace(scene.camera, fov_deg=args.fov)
    Scene.from_dict(scene.to_dict())  # validates the combination (C++ rules)
    return scene


def build_settings(args: argparse.Namespace, default: JndSettings) -> JndSettings:
    """The JND settings of a command: its application's ``default``, with each option given replacing its
    field (--lights, --n-lights, --tau, --dark-faces, --unseen-faces; an option left out keeps the
    default's value, so no default is retyped here)."""
    lights = default.lights
    kind, n = getattr(args, "lights", None), getattr(args, "n_lights", None)
    if kind == "scene":
        lights = None
    elif kind in ("band", "hemisphere"):
        lights = GrazingBandLights() if kind == "band" else HemisphereLights()
    if n is not None:
        if lights is None:
            raise InputError("--n-lights needs a light set: --lights band or hemisphere")
        lights = dataclasses.replace(lights, n=n)
    return default.replace(lights="scene" if lights is None else lights, tau=getattr(args, "tau", None),
                           dark_faces=getattr(args, "dark_faces", None),
                           unseen_faces=getattr(args, "unseen_faces", None)).check()


def lights_name(settings: JndSettings) -> str:
    lights = settings.lights
    return "scene" if lights is None else f"{'band' if isinstance(lights, GrazingBandLights) else 'hemisphere'} {lights.n}"


def progress_bar(args: argparse.Namespace, label: str, unit: str = "vertex"):
    """A tqdm bar on a terminal (stderr), nothing when piped or with --json: ``update(done, total,
    note="")`` sets it (``note``: shown after the counts)."""
    if getattr(args, "json", False) or not sys.stderr.isatty():
        return None
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover - tqdm is a dependency
        return None
    bar = tqdm(total=0, desc=label, unit=unit, file=sys.stderr, leave=False)

    def update(done, total, note=""):
        bar.total = total
        bar.n = done
        if note:
            bar.set_postfix_str(note)
        bar.refresh()
        return True

    update.close = bar.close
    return update


def summary(values: np.ndarray) -> dict:
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return {"count": 0}
    q = np.percentile(v, [5, 50, 95])
    return {"count": int(v.size), "mean": float(v.mean()), "p5": float(q[0]), "median": float(q[1]), "p95": float(q[2]),
            "max": float(v.max())}


def add_common(p: argparse.ArgumentParser, model: bool = False) -> None:
    """The mesh, --json and the scene options every model command takes."""
    p.add_argument("mesh", nargs="?", help="mesh file (default: the bundled sample mesh)")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout and nothing else")
    p.add_argument("--orient-outward", action="store_true",
                   help="turn the mesh's faces outwards first (a mesh wound inwards shows its inside to the "
                        "scene's light and camera; jndmesh.orient_outward, needs libigl)")
    add_scene_options(p, model)


def add_bit_options(p: argparse.ArgumentParser) -> None:
    """The quantization levels tried (default: jndmesh.quantization.DEFAULT_BITS)."""
    from ..quantization import DEFAULT_BITS

    p.add_argument("--min-bits", type=int, help=f"lowest level tried (default {min(DEFAULT_BITS)})")
    p.add_argument("--max-bits", type=int, help=f"highest level tried (default {max(DEFAULT_BITS)})")


def bits(args: argparse.Namespace) -> range:
    from ..quantization import DEFAULT_BITS

    lo = min(DEFAULT_BITS) if args.min_bits is None else args.min_bits
    hi = max(DEFAULT_BITS) if args.max_bits is None else args.max_bits
    if lo > hi:
        raise InputError("--min-bits must not exceed --max-bits")
    return range(lo, hi + 1)


def add_scene_options(p: argparse.ArgumentParser, model: bool = False) -> None:
    g = p.add_argument_group("scene (over --config)")
    g.add_argument("--config", help="scene file (.toml or .json, see jndmesh.Scene.save)")
    g.add_argument("--distance-cm", type=float, help="eye to display distance")
    g.add_argument("--display", help="WIDTHxHEIGHT@DIAGONALin, e.g. 1600x1200@20in")
    g.add_argument("--luminance", type=float, help="display peak luminance, cd/m²")
    g.add_argument("--light", help="dir:x,y,z (towards the light) or point:x,y,z")
    g.add_argument("--energy", type=float, help="light energy")
    g.add_argument("--fov", type=float, help="camera vertical field of view, degrees")
    if model:
        # Left out, each keeps the command's own default (jndmesh.JndSettings, or the application's:
        # quantize ignores the faces the camera does not see).
        j = p.add_argument_group("JND settings (default: the command's, see jndmesh.JndSettings)")
        j.add_argument("--lights", choices=["scene", "band", "hemisphere"],
                       help="the JND's lights: the scene's, or a light-independent set")
        j.add_argument("--n-lights", type=int, help="lights in the set (default: GrazingBandLights' / HemisphereLights')")
        j.add_argument("--tau", type=float, help="detection probability of the threshold")
        j.add_argument("--dark-faces", choices=["count", "ignore"], help="faces unlit before the move")
        j.add_argument("--unseen-faces", choices=["count", "ignore"],
                       help="faces the camera does not see (quantize and batch quantize ignore them)")
