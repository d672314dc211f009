"""Packaging: the wheel built with `pip wheel` and repaired with auditwheel carries the OpenMesh shared
library it needs, and installs and works in a new virtual environment."""

from __future__ import annotations

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.packaging


# Tools installed in the test environment (auditwheel's patchelf) come first on PATH.
BIN = str(Path(sys.executable).parent)


def run(*cmd, env=None, **kw) -> str:
    env = dict(os.environ if env is None else env)
    env["PATH"] = BIN + os.pathsep + env.get("PATH", "")
    proc = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, env=env, **kw)
    assert proc.returncode == 0, f"{cmd} failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}"
    return proc.stdout + proc.stderr


@pytest.fixture(scope="module")
def repaired_wheel(tmp_path_factory) -> tuple[Path, str]:
    tmp = tmp_path_factory.mktemp("wheel")
    run(sys.executable, "-m", "pip", "wheel", "-q", "--no-build-isolation", "--no-deps", "-w", tmp / "dist", ROOT)
    (raw,) = (tmp / "dist").glob("jndmesh-*.whl")
    # auditwheel's report on the raw wheel: the platform tag and the external versioned symbols.
    show = run(sys.executable, "-m", "auditwheel", "show", raw)
    print(show)
    run(sys.executable, "-m", "auditwheel", "repair", "-w", tmp / "wheelhouse", raw)
    (fixed,) = (tmp / "wheelhouse").glob("jndmesh-*.whl")
    print(run(sys.executable, "-m", "auditwheel", "show", fixed))
    return fixed, show


def test_repaired_wheel_vendors_openmesh(repaired_wheel):
    wheel, show = repaired_wheel
    assert "manylinux" in wheel.name
    assert "manylinux" in show
    names = zipfile.ZipFile(wheel).namelist()
    libs = [n for n in names if n.startswith("jndmesh.libs/")]
    assert any("libOpenMeshCore" in n for n in libs), names
    assert any("libgomp" in n for n in libs), names
    assert "jndmesh/data/spot_2930.ply" in names
    assert any(n.startswith("jndmesh/_core") and n.endswith(".so") for n in names)


def test_wheel_installs_and_runs_in_a_new_venv(repaired_wheel, tmp_path):
    wheel, _ = repaired_wheel
    venv = tmp_path / "venv"
    run(sys.executable, "-m", "venv", venv)
    py = venv / "bin" / "python"
    run(py, "-m", "pip", "install", "-q", "--disable-pip-version-check", wheel)
    # Run outside the source tree so that nothing can be imported from it.
    code = (
        "import jndmesh, numpy as np; m = jndmesh.data.sample_mesh(); "
        "print(jndmesh.__version__, m.n_vertices, m.n_faces, m.statistics()['euler_characteristic']); "
        "import jndmesh._core as c; print(c.__file__)"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    out = run(py, "-c", code, cwd=tmp_path, env=env).split()
    assert out[1:4] == ["2930", "5856", "2"]
    core = Path(out[4])
    assert str(core).startswith(str(venv))
    # The extension resolves OpenMesh from the wheel's own copy, not from the system.
    ldd = run("ldd", core)
    line = next(ln for ln in ldd.splitlines() if "libOpenMeshCore" in ln)
    assert "jndmesh.libs" in line, ldd
    assert run(venv / "bin" / "jndmesh", "info", "--json", cwd=tmp_path).count('"vertices": 2930') == 1


def test_wheel_carries_its_licence_and_every_bundled_notice(repaired_wheel):
    """jndmesh's licence in the metadata and .dist-info/licenses; a notice for each library auditwheel
    vendored (OpenMesh, libgomp) and each one compiled in (Eigen, pybind11), in jndmesh/LICENSES."""
    wheel, _ = repaired_wheel
    z = zipfile.ZipFile(wheel)
    names = z.namelist()
    dist = next(n.split("/")[0] for n in names if n.split("/")[0].endswith(".dist-info"))
    assert f"{dist}/licenses/LICENSE" in names
    assert "BSD 3-Clause" in z.read(f"{dist}/licenses/LICENSE").decode()
    meta = z.read(f"{dist}/METADATA").decode()
    assert "License-Expression: BSD-3-Clause" in meta
    notices = {"libOpenMesh": ("OpenMesh.txt", "BSD-3clause"), "libgomp": ("libgomp.txt", "GCC RUNTIME LIBRARY EXCEPTION")}
    vendored = [n for n in names if n.startswith("jndmesh.libs/") and not n.endswith("/")]
    assert vendored
    for lib in vendored:
        (key,) = [k for k in notices if k in lib]  # a vendored library without a notice fails here
        notice, says = notices[key]
        assert says in z.read(f"jndmesh/LICENSES/{notice}").decode(), (lib, notice)
    assert "MPL-2" in z.read("jndmesh/LICENSES/Eigen.txt").decode()
    assert "Redistribution and use in source and binary forms" in z.read("jndmesh/LICENSES/pybind11.txt").decode()
    readme = z.read("jndmesh/LICENSES/README.md").decode()
    for component in ("OpenMesh", "libgomp", "Eigen", "pybind11"):
        assert component in readme


def test_sdist_carries_the_licence_and_the_notices(tmp_path):
    code = "import sys; from scikit_build_core.build import build_sdist; print(build_sdist(sys.argv[1]))"
    name = run(sys.executable, "-c", code, tmp_path, cwd=ROOT).split()[-1]
    import tarfile

    with tarfile.open(tmp_path / name) as tar:
        names = tar.getnames()
    top = names[0].split("/")[0]
    assert f"{top}/LICENSE" in names
    assert f"{top}/python/jndmesh/LICENSES/OpenMesh.txt" in names
    assert not any("/build/" in n or "/.venv/" in n for n in names)
