"""Concurrency and cancellation (issue #8): Python threads running the C++ core at once (the GIL is
released, no shared mutable state) give the sequential results; result views outlive their mesh; a real
Ctrl-C stops a long JND promptly and leaves no partial output file."""

from __future__ import annotations

import gc
import os
import signal
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import jndmesh

NAMES = ["bimba_2502.ply", "lion_vase_2502.ply", "bunny_3301.ply", "sample"]


def work(mesh):
    return (np.array(jndmesh.analyze(mesh).contrast_threshold), np.array(jndmesh.jnd(mesh).threshold),
            np.array(jndmesh.adaptive_subdivide(mesh, max_faces=12000).mesh.faces),
            np.array(jndmesh.rasterize(mesh, width=320, height=240)["face"]), np.array(jndmesh.roughness(mesh)))


def test_threads_give_the_sequential_results(real_mesh):
    meshes = [real_mesh(n) for n in NAMES]
    sequential = [work(m) for m in meshes]
    with ThreadPoolExecutor(max_workers=8) as pool:
        concurrent = list(pool.map(work, meshes * 2))
    for i, got in enumerate(concurrent):
        for a, b in zip(sequential[i % len(meshes)], got):
            np.testing.assert_array_equal(a, b)


def test_threads_actually_overlap_in_cpp(real_mesh):
    # The GIL is released around the C++ work: a pure-Python loop keeps ticking while a JND profile runs.
    mesh = real_mesh("bimba_8857.ply")
    ticks = []
    with ThreadPoolExecutor(max_workers=2) as pool:
        fut = pool.submit(jndmesh.jnd, mesh, lights=jndmesh.GrazingBandLights(n=16))
        while not fut.done():
            ticks.append(time.perf_counter())
            time.sleep(0.005)
        fut.result()
    assert len(ticks) > 5


def test_result_views_outlive_their_mesh(real_mesh):
    mesh = jndmesh.Mesh(np.array(real_mesh("bimba_2502.ply").vertices), np.array(real_mesh("bimba_2502.ply").faces))
    r = jndmesh.jnd(mesh)
    t = r.threshold
    a = jndmesh.analyze(mesh).contrast
    expected_t, expected_a = t.copy(), a.copy()
    del mesh, r
    gc.collect()
    np.testing.assert_array_equal(t, expected_t)
    np.testing.assert_array_equal(a, expected_a)


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_ctrl_c_stops_a_long_jnd_promptly_and_leaves_no_file(real_path, tmp_path):
    out = tmp_path / "jnd.npz"
    # A JND profile of a 35k-vertex mesh under 512 hemisphere lights takes tens of seconds (64 lights,
    # once enough, now take about 2 s).
    p = subprocess.Popen([sys.executable, "-m", "jndmesh", "jnd", str(real_path("bunny_35947.ply")), "--lights",
                          "hemisphere", "--n-lights", "512", "--npz", str(out)], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, cwd=tmp_path,
                         # a suite started in the background (`pytest &`) has SIGINT ignored, and a child
                         # would inherit that: the child gets the default, so that Python handles it.
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    time.sleep(3.0)  # past start-up, inside the C++ search
    assert p.poll() is None, p.communicate()
    t0 = time.perf_counter()
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=30)
    stopped = time.perf_counter() - t0
    assert p.returncode == 130 and "interrupted" in err and "Traceback" not in err, (
        p.returncode, err, out.exists(), signal.getsignal(signal.SIGINT), stopped)
    assert stopped < 2.0
    assert not out.exists() and not list(tmp_path.iterdir())
