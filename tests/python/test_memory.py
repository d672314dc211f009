"""Memory limits (issue #8): a request that cannot fit raises jndmesh.OutOfMemoryError (a MemoryError)
before allocating, instead of the process being killed by the kernel's out-of-memory killer. Each case
runs in a child process under a limit: $JNDMESH_MEMORY_LIMIT, or a real address-space ulimit."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import pytest

import jndmesh


def run_child(code: str, env: dict | None = None) -> dict:
    proc = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True, timeout=300,
                          env={**os.environ, "OPENBLAS_NUM_THREADS": "1", **(env or {})})
    assert proc.returncode == 0, f"child died (status {proc.returncode}): {proc.stderr[-2000:]}"
    return json.loads(proc.stdout.strip().splitlines()[-1])


CALLS = """
import json, jndmesh, numpy as np
mesh = jndmesh.Mesh.load(jndmesh.data.sample_mesh_path())
out = {}
def attempt(name, f):
    try:
        f()
        out[name] = "ok"
    except jndmesh.OutOfMemoryError as e:
        assert isinstance(e, MemoryError) and isinstance(e, jndmesh.Error)
        out[name] = str(e)
"""


def test_available_memory_is_positive_and_follows_the_limit():
    room = jndmesh.available_memory()
    assert room > 16 << 20
    r = run_child("import json, jndmesh; print(json.dumps(jndmesh.available_memory()))", {"JNDMESH_MEMORY_LIMIT": "1M"})
    assert r == 0  # the interpreter's resident set already exceeds 1 MiB


def test_every_large_operation_raises_a_clear_error_over_the_limit():
    # The sample mesh is loaded first (no limit), then a limit just above the resident set is set.
    r = run_child(CALLS + """
import os, resource
rss = int(open("/proc/self/statm").read().split()[1]) * resource.getpagesize()
os.environ["JNDMESH_MEMORY_LIMIT"] = str(rss + (2 << 20))
attempt("mesh", lambda: jndmesh.Mesh(np.zeros((200_000, 3)) + np.arange(200_000)[:, None] * [1, 0, 0] + np.arange(200_000)[:, None] % 7 * [0, 1, 0], np.tile([[0, 1, 2]], (100_000, 1)) + 2 * np.arange(100_000)[:, None]))
attempt("analyze", lambda: jndmesh.analyze(jndmesh.adaptive_subdivide(mesh, max_faces=6000).mesh))
attempt("render", lambda: jndmesh.rasterize(mesh, width=8000, height=8000))
attempt("samples", lambda: jndmesh.mrms(mesh, mesh, samples=50_000_000))
del os.environ["JNDMESH_MEMORY_LIMIT"]
attempt("render_without_limit", lambda: jndmesh.rasterize(mesh, width=800, height=600))
print(json.dumps(out))
""")
    assert "a mesh of 200000 vertices and 100000 faces needs about" in r["mesh"]
    assert "render at 8000x8000 needs about 1953 MiB" in r["render"]
    assert "sampling 50,000,000 surface points" in r["samples"]
    assert r["render_without_limit"] == "ok"
    for key in ("mesh", "render", "samples"):
        assert "MiB are available" in r[key]


def test_unbounded_subdivision_stops_with_an_error_before_the_oom_killer():
    r = run_child(CALLS + """
attempt("subdivide", lambda: jndmesh.adaptive_subdivide(mesh, max_rounds=30, min_pixels=0.0))
print(json.dumps(out))
""", {"JNDMESH_MEMORY_LIMIT": "400M"})
    assert r["subdivide"].startswith("adaptive_subdivide round ")
    assert "set max_faces" in r["subdivide"]


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="RLIMIT_AS and /proc are Linux's")
def test_a_real_address_space_limit_gives_the_error_too():
    # ulimit -v: allocations beyond it fail; jndmesh refuses the request first, with its message.
    r = run_child(CALLS + """
import resource
mapped = int(open("/proc/self/statm").read().split()[0]) * resource.getpagesize()
resource.setrlimit(resource.RLIMIT_AS, (mapped + (1 << 30), resource.RLIM_INFINITY))
attempt("render", lambda: jndmesh.rasterize(mesh, width=16384, height=16384))
attempt("jnd", lambda: jndmesh.jnd(mesh))
print(json.dumps(out))
""")
    assert "render at 16384x16384 needs about 8192 MiB" in r["render"]
    assert r["jnd"] == "ok"  # small requests still work under the limit


def test_the_cli_reports_the_error_with_status_1(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "jndmesh", "render", "--width", "16000", "--height", "16000",
                           "--out", str(tmp_path / "big.png")], capture_output=True, text=True, timeout=120,
                          env={**os.environ, "JNDMESH_MEMORY_LIMIT": "500M"})
    assert proc.returncode == 1
    assert "needs about" in proc.stderr and "Traceback" not in proc.stderr
    assert not list(tmp_path.iterdir())  # no partial output
