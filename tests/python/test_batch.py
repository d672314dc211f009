"""Batch processing (issue #9): one task per mesh, on a local process pool or on Dask, with per-mesh
results written atomically, a summary table, failures recorded, interrupted batches resumed; every
config and result object pickles."""

from __future__ import annotations

import csv
import json
import os
import pickle
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import jndmesh
from jndmesh import batch

SMALL = ["bimba_2502", "lion_vase_2502", "bunny_3301"]
VOLATILE = {"seconds", "cached", "threads"}  # differ between runs and engines, by design


@pytest.fixture
def library(tmp_path, real_path):
    """A directory of three real meshes, the sample mesh and a broken file."""
    d = tmp_path / "library"
    d.mkdir()
    for name in SMALL:
        shutil.copy(real_path(f"{name}.ply"), d)
    shutil.copy(jndmesh.data.sample_mesh_path(), d)
    (d / "broken.ply").write_bytes(b"ply\nformat ascii 1.0\nelement vertex 3\n")
    (d / "notes.txt").write_text("not a mesh")  # ignored: not a mesh extension
    return d


def stable(rows):
    return [{k: v for k, v in r.items() if k not in VOLATILE} for r in rows]


def arrays(out: Path, name: str, task: str) -> dict:
    with np.load(out / f"{name}.{task}.npz") as z:
        return {k: z[k] for k in z.files}


def test_directory_batch_in_process_and_in_a_pool_agree(library, tmp_path):
    seq = batch.run(library, "jnd", out_dir=tmp_path / "seq", workers=1)
    pool = batch.run(library, "jnd", out_dir=tmp_path / "pool", workers=2)
    names = [r["name"] for r in seq]
    assert names == sorted(["broken", "spot_2930", *SMALL])  # the directory's meshes, sorted; notes.txt skipped
    assert stable(seq) == stable(pool)
    assert all(r["threads"] == max(1, (os.cpu_count() or 1) // 2) for r in pool if r["status"] == "ok")
    for name in names:
        if name == "broken":
            continue
        a, b = arrays(tmp_path / "seq", name, "jnd"), arrays(tmp_path / "pool", name, "jnd")
        assert a.keys() == b.keys() == {"threshold", "saturated", "light_index"}
        for k in a:
            np.testing.assert_array_equal(a[k], b[k])
    # The stored thresholds are jnd()'s own.
    mesh = jndmesh.Mesh.load(library / "bimba_2502.ply")
    np.testing.assert_array_equal(arrays(tmp_path / "seq", "bimba_2502", "jnd")["threshold"], jndmesh.jnd(mesh).threshold)
    row = next(r for r in seq if r["name"] == "bimba_2502")
    t = np.asarray(jndmesh.jnd(mesh).threshold)
    assert row["median_jnd"] == pytest.approx(float(np.median(t[~np.asarray(jndmesh.jnd(mesh).saturated)])), rel=1e-12)
    assert row["vertices"] == 2502 and row["faces"] == 5000 and row["status"] == "ok"


def test_a_failing_mesh_records_its_error_and_the_batch_goes_on(library, tmp_path):
    rows = batch.run(library, "analyze", out_dir=tmp_path / "out", workers=2)
    by = {r["name"]: r for r in rows}
    assert by["broken"]["status"] == "error"
    assert "MeshIOError" in by["broken"]["error"] and "broken.ply" in by["broken"]["error"]
    assert all(by[n]["status"] == "ok" for n in SMALL)
    summary = list(csv.DictReader((tmp_path / "out" / "summary.csv").open()))
    assert [r["name"] for r in summary] == [r["name"] for r in rows]
    assert {"mesh", "vertices", "seconds", "status", "visible_faces"} <= set(summary[0])
    assert json.loads((tmp_path / "out" / "summary.json").read_text()) == json.loads(json.dumps(rows))
    # analyze's figures against analyze() itself.
    a = jndmesh.analyze(jndmesh.Mesh.load(library / "lion_vase_2502.ply"))
    assert by["lion_vase_2502"]["visible_faces"] == int(np.sum(np.asarray(a.normalized_contrast) > 1))
    assert by["lion_vase_2502"]["mean_contrast"] == pytest.approx(float(np.mean(a.contrast)), rel=1e-12)


def test_rerun_reuses_complete_results_and_redoes_the_rest(library, tmp_path):
    out = tmp_path / "out"
    first = batch.run(library, "jnd", out_dir=out, workers=1)
    (out / "bimba_2502.jnd.json").unlink()  # as if interrupted before it finished
    (out / "bunny_3301.jnd.json").write_text("{\"truncated")  # a damaged result is not complete
    again = batch.run(library, "jnd", out_dir=out, workers=1)
    cached = {r["name"]: r["cached"] for r in again}
    assert cached == {"bimba_2502": False, "bunny_3301": False, "lion_vase_2502": True, "spot_2930": True,
                      "broken": False}  # failures are retried
    assert stable(first) == stable(again)
    # Other settings do not reuse them.
    far = batch.run(library, "jnd", jndmesh.Scene(viewer=jndmesh.Viewer(distance_cm=100)), out_dir=out, workers=1)
    assert not any(r["cached"] for r in far)
    assert not list(out.glob(".jndmesh-tmp-*"))


def test_an_interrupted_batch_resumes(library, tmp_path):
    out = tmp_path / "out"

    def stop_after_two(done, total, row):
        if done == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        batch.run(library, "analyze", out_dir=out, workers=1, progress=stop_after_two)
    written = sorted(p.name for p in out.glob("*.analyze.json"))
    assert written == ["bimba_2502.analyze.json", "broken.analyze.json"]  # the first two, in order
    assert not (out / "summary.csv").exists() and not list(out.glob(".jndmesh-tmp-*"))
    rows = batch.run(library, "analyze", out_dir=out, workers=1)
    assert [r["name"] for r in rows if r["cached"]] == ["bimba_2502"]  # the failed one is retried


def test_an_interrupted_pool_stops_without_waiting_for_the_queue(library, tmp_path):
    out = tmp_path / "out"
    seen = []

    def stop_at_first(done, total, row):
        seen.append(row["name"])
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        batch.run(library, "jnd", out_dir=out, workers=2, progress=stop_at_first)
    assert len(seen) == 1 and not (out / "summary.csv").exists()
    rows = batch.run(library, "jnd", out_dir=out, workers=2)
    first = next(r for r in rows if r["name"] == seen[0])
    assert first["cached"] or first["name"] == "broken"  # a finished mesh is kept, not redone
    assert all(r["status"] == "ok" for r in rows if r["name"] != "broken")
    assert not list(out.glob(".jndmesh-tmp-*"))


def test_quantize_task_gives_select_quantizations_level(library, tmp_path):
    rows = batch.run([library / "bimba_2502.ply", library / "lion_vase_2502.ply"], "quantize", out_dir=tmp_path / "q",
                     workers=2, lights=None)
    for r in rows:
        q = jndmesh.select_quantization(jndmesh.Mesh.load(r["mesh"]), lights=None)
        assert r["bits"] == q.bits and r["score"] == pytest.approx(q.score, rel=1e-12)
        assert r["gltfpack_vp"] == q.gltfpack_vp
        z = arrays(tmp_path / "q", r["name"], "quantize")
        np.testing.assert_array_equal(z["theta"], q.theta[0])


def test_an_edited_mesh_is_recomputed_and_arrays_never_mix_settings(library, tmp_path):
    out = tmp_path / "out"
    batch.run([library / "bimba_2502.ply"], "jnd", out_dir=out, workers=1)
    shutil.copy(library / "lion_vase_2502.ply", library / "bimba_2502.ply")  # same name, another mesh
    rows = batch.run([library / "bimba_2502.ply"], "jnd", out_dir=out, workers=1)
    assert not rows[0]["cached"]
    lion = jndmesh.jnd(jndmesh.Mesh.load(library / "lion_vase_2502.ply"))
    np.testing.assert_array_equal(arrays(out, "bimba_2502", "jnd")["threshold"], lion.threshold)
    # Paths are absolute in the rows (workers on other machines resolve nothing relative).
    assert Path(rows[0]["mesh"]).is_absolute()


def test_write_errors_are_recorded_not_raised(library, tmp_path):
    out = tmp_path / "ro"
    out.mkdir()
    (out / "bimba_2502.jnd.json").mkdir()  # a directory where the result file must go
    rows = batch.run([library / "bimba_2502.ply", library / "lion_vase_2502.ply"], "jnd", out_dir=out, workers=1)
    assert rows[0]["status"] == "error" and "could not write its results" in rows[0]["error"]
    assert rows[1]["status"] == "ok"


def test_manifest_with_relative_paths_comments_and_duplicate_stems(library, tmp_path):
    other = tmp_path / "other"
    other.mkdir()
    shutil.copy(library / "bimba_2502.ply", other)
    manifest = tmp_path / "list.txt"
    manifest.write_text("# two meshes with one stem\nlibrary/bimba_2502.ply\n\nother/bimba_2502.ply  # a copy\n"
                        "library/bimba_2502.ply\n")  # listed twice: run once
    rows = batch.run(manifest, "analyze", out_dir=tmp_path / "out", workers=1)
    assert len(rows) == 2 and rows[0]["name"] != rows[1]["name"]
    assert all(r["name"].startswith("bimba_2502-") and r["status"] == "ok" for r in rows)
    with pytest.raises(jndmesh.MeshIOError):
        batch.run(tmp_path / "missing.txt", "analyze")
    with pytest.raises(jndmesh.InputError):
        batch.run(library, "smooth")


def test_dask_local_cluster_with_two_workers_equals_sequential(library, tmp_path):
    distributed = pytest.importorskip("distributed")
    seq = batch.run(library, "jnd", out_dir=tmp_path / "seq", workers=1)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        rows = batch.run(library, "jnd", client=client, out_dir=tmp_path / "dask")
        # One OpenMP thread per worker (threads default to 1 under Dask): no oversubscription.
        assert set(client.run(jndmesh.num_threads).values()) == {1}
        assert {r["threads"] for r in rows if r["status"] == "ok"} == {1}
    assert stable(rows) == stable(seq)
    for r in seq:
        if r["status"] == "ok":
            np.testing.assert_array_equal(arrays(tmp_path / "seq", r["name"], "jnd")["threshold"],
                                          arrays(tmp_path / "dask", r["name"], "jnd")["threshold"])


def test_cli_batch_writes_results_and_summary(library, tmp_path):
    out = tmp_path / "cli"
    cmd = [sys.executable, "-m", "jndmesh", "batch", str(library), "--task", "analyze", "--out", str(out), "--workers", "2"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 1, proc.stderr  # one mesh failed: status 1, the rest done
    assert "5 meshes, 1 failed" in proc.stdout and "broken" in proc.stdout
    assert (out / "summary.csv").is_file() and (out / "spot_2930.analyze.npz").is_file()
    proc = subprocess.run(cmd + ["--json"], capture_output=True, text=True, timeout=300)
    info = json.loads(proc.stdout)
    assert info["meshes"] == 5 and info["failed"] == 1 and info["cached"] == 4
    proc = subprocess.run([sys.executable, "-m", "jndmesh", "batch", str(library / "nothing"), "--task", "jnd",
                           "--out", str(out)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 1 and "no such manifest or directory" in proc.stderr


def test_cli_batch_on_dask_local(library, tmp_path):
    pytest.importorskip("distributed")
    keep = tmp_path / "lib2"
    keep.mkdir()
    for name in SMALL[:2]:
        shutil.copy(library / f"{name}.ply", keep)
    proc = subprocess.run([sys.executable, "-m", "jndmesh", "batch", str(keep), "--task", "jnd", "--out",
                           str(tmp_path / "o"), "--dask", "local", "--workers", "2", "--json"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    info = json.loads(proc.stdout)
    assert info["meshes"] == 2 and info["failed"] == 0


def test_every_config_and_result_object_pickles(real_mesh):
    mesh = real_mesh("bimba_2502.ply")
    scene = jndmesh.Scene(viewer=jndmesh.Viewer(distance_cm=80))
    j = jndmesh.jnd(mesh)
    objects = {
        "Mesh": mesh, "Scene": scene, "GrazingBandLights": jndmesh.GrazingBandLights(n=8),
        "HemisphereLights": jndmesh.HemisphereLights(n=8), "JndResult": j, "FaceAnalysis": jndmesh.analyze(mesh),
        "EdgeAnalysis": jndmesh.analyze(mesh, jndmesh.Scene(shading="flat")),
        "Visibility": jndmesh.visibility(mesh, np.asarray(mesh.vertices) * 1.0001, scene),
        "QuantizationResult": jndmesh.select_quantization(mesh, lights=None),
        "Subdivision": jndmesh.adaptive_subdivide(mesh, max_faces=8000),
        "Simplification": jndmesh.simplify(mesh, target_faces=3000),
        "Noise": jndmesh.inject_noise(mesh, "uniform", beta=1e-4, seed=1),
        "SurfaceDistance": jndmesh.surface_distance(mesh, mesh, samples=2000),
        "Job": batch.Job("x.ply", "jnd", "x", scene, jndmesh.GrazingBandLights(n=4)),
    }
    for name, obj in objects.items():
        back = pickle.loads(pickle.dumps(obj))
        assert type(back) is type(obj), name
    back = pickle.loads(pickle.dumps(j))
    for attr in ("threshold", "saturated", "deciding_face", "decided_by_dark_face", "light_index"):
        np.testing.assert_array_equal(getattr(back, attr), getattr(j, attr))
    assert (back.tau, back.search, back.evaluations) == (j.tau, j.search, j.evaluations)
    fa = objects["FaceAnalysis"]
    fb = pickle.loads(pickle.dumps(fa))
    for attr in ("contrast", "brightest", "darkest", "frequency", "regularity", "contrast_threshold", "degenerate"):
        np.testing.assert_array_equal(getattr(fb, attr), getattr(fa, attr))
    assert fb.global_luminance == fa.global_luminance and fb.n_degenerate == fa.n_degenerate
    ea = objects["EdgeAnalysis"]
    eb = pickle.loads(pickle.dumps(ea))
    np.testing.assert_array_equal(eb.edges, ea.edges)
    np.testing.assert_array_equal(eb.contrast, ea.contrast)
    m2 = pickle.loads(pickle.dumps(mesh))
    np.testing.assert_array_equal(m2.vertices, mesh.vertices)
    np.testing.assert_array_equal(m2.faces, mesh.faces)
