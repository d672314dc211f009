"""Optional parts fail cleanly on a base install (the extras issue: "each must check its extra before any
work and raise one clear error naming it"). Each case runs in a fresh interpreter where the extra's modules
cannot be imported, and where the model's work functions stop the process if reached: the call must raise
jndmesh.MissingExtra naming ``pip install 'jndmesh[EXTRA]'`` (the CLI: exit status 1, one line on stderr,
no traceback) before any of that work, and write no file."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import jndmesh
from jndmesh.extras import EXTRAS

PRELUDE = """
import sys
for m in {blocked!r}:
    sys.modules[m] = None  # import m raises ImportError: a base install without the extra
import numpy as np
import jndmesh, jndmesh._core as c

def _work(*a, **k):
    print("WORK STARTED", flush=True)
    raise SystemExit(3)

for name in ("jnd_many", "analyze", "analyze_flat", "visibility", "displacement_probabilities"):
    setattr(c, name, _work)
M = jndmesh.data.sample_mesh()
"""


def blocked(extra):
    return [module for module, _ in EXTRAS[extra]]


def run_python(extra, body, tmp_path):
    code = PRELUDE.format(blocked=blocked(extra)) + textwrap.dedent(body)
    env = dict(os.environ, PYTHONWARNINGS="ignore")
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, env=env,
                          timeout=120)


LIBRARY = {
    "render": ("pictures", "jndmesh.render(M, path='out.png')"),
    "render values": ("pictures", "jndmesh.render(M, values=np.arange(M.n_vertices, dtype=float), path='out.png')"),
    "plot_csf": ("pictures", "jndmesh.plots.plot_csf(path='out.png')"),
    "write_ply": ("pictures", "from jndmesh.ply import write_ply; write_ply('out.ply', M.vertices, M.faces, "
                              "{'q': np.zeros(M.n_vertices)})"),
    "visibility against a mesh": ("geometry", "jndmesh.visibility(M, jndmesh.Mesh(M.vertices, M.faces[:, ::-1].copy()))"),
    "mrms": ("geometry", "jndmesh.mrms(M, M)"),
    "orient_outward": ("geometry", "jndmesh.orient_outward(M)"),
    "encode_draco": ("draco", "jndmesh.encode_draco(M, 'out.drc')"),
    "read_gltf": ("gltf", "jndmesh.gltf.read_gltf('model.glb')"),
    "as_mesh of a .glb": ("gltf", "jndmesh.jnd('model.glb')"),
    "batch on Dask": ("dask", "jndmesh.batch.run([jndmesh.data.sample_mesh_path()], 'jnd', client=object(), out_dir='out')"),
}


@pytest.mark.parametrize("case", sorted(LIBRARY))
def test_library_call_without_its_extra_raises_missing_extra_first(case, tmp_path):
    extra, call = LIBRARY[case]
    body = f"""
    try:
        {call}
    except jndmesh.MissingExtra as exc:
        assert isinstance(exc, ImportError) and exc.extra == {extra!r}
        print("MISSING:", exc)
    """
    proc = run_python(extra, body, tmp_path)
    assert "WORK STARTED" not in proc.stdout, (case, proc.stdout, proc.stderr)
    assert proc.returncode == 0, (case, proc.stdout, proc.stderr)
    assert f"pip install 'jndmesh[{extra}]'" in proc.stdout, proc.stdout
    assert not any(tmp_path.iterdir()), list(tmp_path.iterdir())


def _other_connectivity(tmp_path):
    m = jndmesh.data.sample_mesh()
    tmp_path.mkdir(exist_ok=True)
    path = tmp_path / "other.ply"
    jndmesh.Mesh(np.asarray(m.vertices), np.asarray(m.faces)[:, ::-1].copy()).save(path)
    return path


CLI = {
    "render": ("pictures", ["render", "--out", "out.png"]),
    "render --values jnd": ("pictures", ["render", "--values", "jnd", "--out", "out.png"]),
    "csf": ("pictures", ["csf", "--out", "out.png"]),
    "analyze --ply": ("pictures", ["analyze", "--ply", "out.ply"]),
    "jnd --ply": ("pictures", ["jnd", "--ply", "out.ply"]),
    "quantize --plot": ("pictures", ["quantize", "--plot", "out.png"]),
    "quantize --draco": ("draco", ["quantize", "--draco", "out.drc"]),
    "batch --dask": ("dask", ["batch", "SAMPLE", "--task", "jnd", "--out", "out", "--dask", "local"]),
    "visibility, other connectivity": ("geometry", ["visibility", "SAMPLE", "OTHER"]),
    "analyze model.glb": ("gltf", ["analyze", "model.glb"]),
    "quantize model.glb": ("gltf", ["quantize", "model.glb", "--out", "out.glb"]),
}


@pytest.mark.parametrize("case", sorted(CLI))
def test_command_without_its_extra_fails_in_one_line_first(case, tmp_path):
    extra, argv = CLI[case]
    other = _other_connectivity(tmp_path.parent / f"{tmp_path.name}_in") if "OTHER" in argv else None
    sample = str(jndmesh.data.sample_mesh_path())
    argv = [sample if a == "SAMPLE" else str(other) if a == "OTHER" else a for a in argv]
    body = f"""
    from jndmesh.cli import main
    sys.exit(main({argv!r}))
    """
    proc = run_python(extra, body, tmp_path)
    assert "WORK STARTED" not in proc.stdout, (case, proc.stdout, proc.stderr)
    assert proc.returncode == 1, (case, proc.returncode, proc.stdout, proc.stderr)
    err = proc.stderr.strip().splitlines()
    assert len(err) == 1 and "Traceback" not in proc.stderr, proc.stderr
    assert f"pip install 'jndmesh[{extra}]'" in err[0]
    assert not any(tmp_path.iterdir()), list(tmp_path.iterdir())


def test_every_extra_is_declared_in_pyproject():
    """The extras the code requires are pyproject's optional-dependencies, with the distribution each imports."""
    from pathlib import Path

    try:
        import tomllib
    except ImportError:  # Python < 3.11
        import tomli as tomllib
    root = Path(__file__).resolve().parents[2]
    declared = tomllib.loads((root / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    for extra, modules in EXTRAS.items():
        assert extra in declared, extra
        for _, dist in modules:
            assert any(req.lower().startswith(dist.lower()) for req in declared[extra]), (extra, dist)
