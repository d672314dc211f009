"""jndmesh's optional parts and the extra that installs each (``pip install 'jndmesh[NAME]'``, pyproject's
optional-dependencies). A function or command that needs one calls :func:`require` before any work, so a
base install fails at once with one :class:`MissingExtra` naming what to install, not with a
``ModuleNotFoundError`` traceback after the expensive part."""

from __future__ import annotations

import importlib
from typing import Dict, Tuple

#: extra -> ((module, distribution), ...): what each extra installs, and what it enables (README, "Extras").
EXTRAS: Dict[str, Tuple[Tuple[str, str], ...]] = {
    "pictures": (("PIL", "Pillow"), ("matplotlib", "matplotlib")),  # render, plots, csf, PLY colour maps
    "geometry": (("igl", "libigl"),),  # visibility against another connectivity, mrms / hausdorff, orient_outward
    "draco": (("DracoPy", "DracoPy"),),  # encode_draco, quantize --draco
    "gltf": (("pygltflib", "pygltflib"),),  # glTF / GLB input, quantize_gltf
    "dask": (("distributed", "dask[distributed]"),),  # batch on Dask (client=, --dask, --scheduler)
}


class MissingExtra(ImportError):
    """An optional part of jndmesh is not installed; the message names the extra to install."""

    def __init__(self, message: str, extra: str, module: str):
        super().__init__(message, name=module)
        self.extra = extra


def require(extra: str, what: str) -> None:
    """Import the modules of ``extra`` or raise MissingExtra: "``what`` needs ...: pip install 'jndmesh[extra]'"."""
    for module, dist in EXTRAS[extra]:
        try:
            importlib.import_module(module)
        except ImportError:
            raise MissingExtra(f"{what} needs the optional part '{extra}' ({dist} is not installed): "
                               f"pip install 'jndmesh[{extra}]'", extra, module) from None


__all__ = ["EXTRAS", "MissingExtra", "require"]
