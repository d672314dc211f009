"""atheris target on jndmesh's Python entry points (issue #8): Mesh construction from arbitrary arrays,
Mesh.load of arbitrary bytes, and analyze / jnd / roughness / rasterize on what loads. Every exception
must be a jndmesh.Error (or an OSError from a file); anything else, or a crash, is a finding.
Run by scripts/fuzz.sh:  python fuzz/fuzz_python.py -max_total_time=60"""

import os
import sys
import tempfile

import atheris

with atheris.instrument_imports():
    import numpy as np

    import jndmesh

EXTS = [".ply", ".obj", ".off", ".stl", ".om"]
TMP = tempfile.mkdtemp(prefix="jndmesh_atheris_")


def exercise(mesh):
    jndmesh.analyze(mesh)
    jndmesh.jnd(mesh)
    jndmesh.roughness(mesh)
    jndmesh.rasterize(mesh, width=32, height=24)


def one_input(data: bytes) -> None:
    fdp = atheris.FuzzedDataProvider(data)
    try:
        if fdp.ConsumeBool():
            nv, nf = fdp.ConsumeIntInRange(0, 24), fdp.ConsumeIntInRange(0, 32)
            V = np.array(fdp.ConsumeFloatListInRange(3 * nv, -1e3, 1e3) if fdp.ConsumeBool()
                         else fdp.ConsumeFloatList(3 * nv), dtype=np.float64)
            F = np.array(fdp.ConsumeIntListInRange(3 * nf, -2, nv + 1), dtype=np.int64)
            if V.size != 3 * nv or F.size != 3 * nf:
                return
            exercise(jndmesh.Mesh(V.reshape(nv, 3), F.reshape(nf, 3)))
        else:
            path = os.path.join(TMP, "m" + EXTS[fdp.ConsumeIntInRange(0, 4)])
            with open(path, "wb") as f:
                f.write(fdp.ConsumeBytes(fdp.remaining_bytes()))
            exercise(jndmesh.Mesh.load(path))
    except jndmesh.Error:
        pass
    except RuntimeWarning:
        pass


if __name__ == "__main__":
    import warnings

    warnings.simplefilter("ignore")
    atheris.Setup(sys.argv, one_input)
    atheris.Fuzz()
