"""Command line: ``jndmesh`` (console script) and ``python -m jndmesh``.

Every command runs without arguments on the bundled sample mesh. Errors go to stderr with exit
status 1 (2 for usage errors), without a traceback unless ``--debug`` is given. ``--json`` prints one
JSON object on stdout and nothing else. Output files are written to a temporary name and renamed, so an
interrupted run leaves no partial file.

Layout: ``context.py`` (the CommandContext every command gets, and the options several share), then one
module per family of commands, each holding its commands' options next to their code: ``inspect``
(info, analyze, csf), ``profile`` (jnd, visibility), ``apply`` (noise, quantize, subdivide, simplify),
``picture`` (render), ``library`` (batch).
"""

from __future__ import annotations

import argparse
import sys

from .. import Error, __version__
from ..extras import MissingExtra, require
from ..gltf import is_gltf
from . import apply, inspect, library, picture, profile
from .context import CommandContext

COMMAND_MODULES = (inspect, profile, apply, picture, library)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="jndmesh", description="Visibility of geometric changes on 3D meshes.")
    parser.add_argument("--version", action="version", version=f"jndmesh {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    sub = parser.add_subparsers(dest="command", required=True)
    for module in COMMAND_MODULES:
        module.register(sub)
    for command in sub.choices.values():
        # --debug after the command too (SUPPRESS: not given there, the one before it stands); every
        # option's default shown in --help.
        command.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks on errors")
        command.formatter_class = argparse.ArgumentDefaultsHelpFormatter
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        for extra, what in args.extras(args) if hasattr(args, "extras") else ():
            require(extra, what)  # before any work (a base install lacks them)
        if is_gltf(getattr(args, "mesh", None)):
            require("gltf", "glTF input")
        return args.func(CommandContext(args))
    except KeyboardInterrupt:
        print(f"jndmesh {args.command}: interrupted", file=sys.stderr)
        return 130
    except (Error, MissingExtra, OSError, ValueError, TypeError, OverflowError) as exc:
        # One line whatever failed (an option beyond what the core takes gave pybind11's many-line
        # "incompatible function arguments", with the whole scene); --debug shows the traceback.
        if args.debug:
            raise
        print(f"jndmesh {args.command}: error: {' '.join(str(exc).split())[:500]}", file=sys.stderr)
        return 1


__all__ = ["CommandContext", "build_parser", "main"]
