"""What the benchmark scripts share: the real-mesh folder, the common options, the table header."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

DEFAULT_MESHES = Path(__file__).resolve().parents[1].parent / "shared" / "meshes"


def parser(doc: str, repeat: int) -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=repeat, help="runs per measurement (the best is kept)")
    ap.add_argument("--meshes", type=Path, default=Path(os.environ.get("JNDMESH_MESHES", DEFAULT_MESHES)),
                    help="folder of the shared real meshes ($JNDMESH_MESHES)")
    return ap


def mesh_paths(folder: Path) -> list[Path]:
    """The PLY meshes of the folder, smallest first."""
    return sorted(folder.glob("*.ply"), key=lambda p: p.stat().st_size)


def print_header(header: str) -> None:
    print(header)
    print("-" * len(header))
