"""The command line, run as users run it: ``python -m jndmesh`` and the ``jndmesh`` console script,
in subprocesses."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import jndmesh

CONSOLE_SCRIPT = Path(sys.executable).parent / "jndmesh"
STAT_KEYS = {"vertices", "faces", "edges", "boundary_edges", "unreferenced_vertices", "zero_area_faces",
             "euler_characteristic", "surface_area", "min_edge_length", "mean_edge_length", "max_edge_length"}
JSON_KEYS = STAT_KEYS | {"mesh", "bounds_min", "bounds_max", "diagonal", "closed"}


def run_module(*args, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "jndmesh", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, timeout=120)


def run_script(*args, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run([str(CONSOLE_SCRIPT), *map(str, args)], capture_output=True, text=True, cwd=cwd,
                          timeout=120)


RUNNERS = [pytest.param(run_module, id="python-m"), pytest.param(run_script, id="console-script")]


def test_console_script_is_installed():
    assert CONSOLE_SCRIPT.is_file(), f"{CONSOLE_SCRIPT} missing: is jndmesh installed in this environment?"


def parse_table(stdout: str) -> dict[str, str]:
    """`key  value` rows (keys may contain single spaces; columns are two or more spaces apart)."""
    rows = {}
    for line in stdout.splitlines():
        key, sep, value = line.partition("  ")
        assert sep, f"not a table row: {line!r}"
        rows[key.strip()] = value.strip()
    return rows


@pytest.mark.parametrize("run", RUNNERS)
def test_info_table_on_the_sample_mesh(run, tmp_path, sample_mesh):
    proc = run("info", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""
    rows = parse_table(proc.stdout)
    assert rows["mesh"] == str(jndmesh.data.sample_mesh_path())
    assert rows["vertices"] == "2,930"
    assert rows["faces"] == "5,856"
    assert rows["edges"] == "8,784"
    assert rows["boundary edges"] == "0"
    assert rows["unreferenced vertices"] == "0"
    assert rows["Euler characteristic"] == "2"
    assert float(rows["diagonal"]) == pytest.approx(sample_mesh.diagonal, rel=1e-5)  # printed with 6 digits
    assert float(rows["surface area"]) == pytest.approx(sample_mesh.statistics()["surface_area"], rel=1e-5)
    assert int(rows["threads"]) >= 1


@pytest.mark.parametrize("run", RUNNERS)
def test_info_json_on_the_sample_mesh(run, tmp_path, sample_mesh):
    proc = run("info", "--json", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.count("\n") == 1  # exactly one JSON object on one line
    info = json.loads(proc.stdout)
    assert set(info) == JSON_KEYS
    assert info["mesh"] == str(jndmesh.data.sample_mesh_path())
    stats = sample_mesh.statistics()
    for key in STAT_KEYS:
        assert info[key] == stats[key], key  # JSON keeps doubles exactly (repr round trip)
    np.testing.assert_array_equal(info["bounds_min"], sample_mesh.bounds[0])
    np.testing.assert_array_equal(info["bounds_max"], sample_mesh.bounds[1])
    assert info["diagonal"] == sample_mesh.diagonal
    assert info["closed"] is True


def test_info_json_on_an_open_real_mesh(real_path, real_mesh, tmp_path):
    path = real_path("bunny_35947.ply")
    proc = run_module("info", path, "--json", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    info = json.loads(proc.stdout)
    assert info["mesh"] == str(path)
    assert info["closed"] is False
    assert info["boundary_edges"] == 223
    assert info["unreferenced_vertices"] == 1113
    assert {k: info[k] for k in STAT_KEYS} == real_mesh("bunny_35947.ply").statistics()


def test_info_on_a_relative_path(tmp_path, sample_mesh):
    sample_mesh.save(tmp_path / "copy.off")
    proc = run_script("info", "copy.off", "--json", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    info = json.loads(proc.stdout)
    assert info["mesh"] == "copy.off"
    assert (info["vertices"], info["faces"]) == (2930, 5856)


def bad_inputs(tmp_path: Path) -> dict[str, tuple[Path, str]]:
    (tmp_path / "half.ply").write_bytes(jndmesh.data.sample_mesh_path().read_bytes()[:50_000])
    (tmp_path / "mesh.xyz").write_text("0 0 0\n")
    (tmp_path / "oor.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n")
    return {
        "missing": (tmp_path / "missing.ply", "no such file"),
        "truncated": (tmp_path / "half.ply", "truncated or corrupt"),
        "unsupported": (tmp_path / "mesh.xyz", "unsupported file format '.xyz'"),
        "bad index": (tmp_path / "oor.obj", "face 0 refers to vertex 3"),
    }


@pytest.mark.parametrize("case", ["missing", "truncated", "unsupported", "bad index"])
@pytest.mark.parametrize("run", RUNNERS)
def test_errors_go_to_stderr_with_status_1_and_no_traceback(run, tmp_path, case):
    path, message = bad_inputs(tmp_path)[case]
    proc = run("info", path, cwd=tmp_path)
    assert proc.returncode == 1
    assert proc.stdout == ""
    assert proc.stderr.startswith("jndmesh info: error: ")
    assert message in proc.stderr and str(path) in proc.stderr
    assert "Traceback" not in proc.stderr
    assert proc.stderr.count("\n") == 1


@pytest.mark.parametrize("run", RUNNERS)
def test_debug_shows_the_traceback(run, tmp_path):
    proc = run("--debug", "info", tmp_path / "missing.ply", cwd=tmp_path)
    assert proc.returncode == 1
    assert "Traceback (most recent call last)" in proc.stderr
    assert "MeshIOError" in proc.stderr and "no such file" in proc.stderr


@pytest.mark.parametrize("args", [[], ["frobnicate"], ["info", "--bogus"]], ids=["no command", "unknown", "bad option"])
def test_usage_errors_exit_with_status_2(args, tmp_path):
    proc = run_module(*args, cwd=tmp_path)
    assert proc.returncode == 2
    assert proc.stdout == ""
    assert "usage: jndmesh" in proc.stderr
    assert "Traceback" not in proc.stderr


@pytest.mark.parametrize("run", RUNNERS)
def test_version(run, tmp_path):
    proc = run("--version", cwd=tmp_path)
    assert proc.returncode == 0
    assert proc.stdout.strip() == f"jndmesh {jndmesh.__version__}"


def test_help_lists_the_info_command(tmp_path):
    proc = run_module("--help", cwd=tmp_path)
    assert proc.returncode == 0
    assert "info" in proc.stdout and "--debug" in proc.stdout


def test_main_function_in_process(capsys, sample_mesh):
    """cli.main() is the console script's entry point; it returns the exit status."""
    from jndmesh.cli import main

    assert main(["info", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["faces"] == sample_mesh.n_faces
    assert main(["info", "/nonexistent/mesh.ply"]) == 1
    captured = capsys.readouterr()
    assert captured.out == "" and "no such file" in captured.err


def test_analyze_json_matches_the_python_api(tmp_path, sample_mesh):
    proc = run_module("analyze", "--json", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""
    info = json.loads(proc.stdout)
    result = jndmesh.analyze(sample_mesh)
    assert info["count"] == sample_mesh.n_faces
    assert info["elements"] == "faces"
    assert info["global_luminance"] == 300.0
    assert info["visible"] == int(np.count_nonzero(result.normalized_contrast > 1))
    assert info["contrast"]["mean"] == pytest.approx(float(np.mean(result.contrast)), rel=1e-12)
    finite = result.contrast_threshold[np.isfinite(result.contrast_threshold)]
    assert info["threshold"]["count"] == finite.size
    assert info["threshold"]["median"] == pytest.approx(float(np.median(finite)), rel=1e-12)


def test_analyze_reads_a_scene_file(tmp_path, sample_mesh):
    scene = jndmesh.Scene(viewer=jndmesh.Viewer(distance_cm=100), shading="flat")
    scene.save(tmp_path / "study.toml")
    proc = run_module("analyze", "--config", str(tmp_path / "study.toml"), "--json", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    info = json.loads(proc.stdout)
    assert info["elements"] == "edges"
    assert info["count"] == len(jndmesh.analyze(sample_mesh, scene))


def test_analyze_table_and_bad_config(tmp_path):
    proc = run_module("analyze", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "faces with visible contrast" in proc.stdout
    assert "threshold" in proc.stdout
    (tmp_path / "bad.toml").write_text("[viewer]\ndistance_cm = -3\n")
    proc = run_module("analyze", "--config", str(tmp_path / "bad.toml"), cwd=tmp_path)
    assert proc.returncode == 1
    assert "viewer distance must be positive" in proc.stderr
    assert "Traceback" not in proc.stderr


# ---- the application commands (issue #7, first part) -------------------------------------------

def run_json(*args, cwd):
    r = run_module(*args, "--json", cwd=cwd)
    assert r.returncode == 0, r.stderr
    assert r.stderr == "" or "Warning" in r.stderr
    return json.loads(r.stdout)  # one JSON object and nothing else


def test_jnd_command_matches_the_api_and_writes_npz(tmp_path, sample_mesh):
    info = run_json("jnd", "--npz", tmp_path / "j.npz", cwd=tmp_path)
    expected = np.asarray(jndmesh.jnd(sample_mesh).threshold)
    assert info["vertices"] == sample_mesh.n_vertices
    assert info["threshold"]["median"] == pytest.approx(float(np.median(expected)), rel=1e-12)
    with np.load(tmp_path / "j.npz") as z:
        np.testing.assert_array_equal(z["threshold"], expected)
    band = run_json("jnd", "--lights", "band", "--n-lights", "8", cwd=tmp_path)
    assert band["threshold"]["median"] < info["threshold"]["median"]


def test_noise_quantize_subdivide_simplify_write_their_meshes(tmp_path, sample_mesh):
    noise = run_json("noise", "--mode", "uniform", "--beta", "0.001", "--seed", "3", "--out", tmp_path / "n.ply", cwd=tmp_path)
    noisy = jndmesh.Mesh.load(tmp_path / "n.ply")
    np.testing.assert_array_equal(noisy.faces, sample_mesh.faces)
    # PLY stores single precision: the displacement is 1e-3 to float32 rounding.
    d = np.linalg.norm(np.asarray(noisy.vertices) - np.asarray(sample_mesh.vertices), axis=1)
    np.testing.assert_allclose(d, 1e-3, rtol=1e-3)
    assert noise["magnitude"]["median"] == pytest.approx(1e-3)
    vis = run_json("visibility", tmp_path / "n.ply", cwd=tmp_path)
    assert vis["same_connectivity"] and vis["score"] > 0
    q = run_json("quantize", "--lights", "scene", "--out", tmp_path / "q.obj", "--plot", tmp_path / "q.png", cwd=tmp_path)
    assert q["bits"] == jndmesh.select_quantization(sample_mesh, lights=None).bits and q["gltfpack_vp"] == q["bits"]
    assert jndmesh.Mesh.load(tmp_path / "q.obj").n_faces == sample_mesh.n_faces
    s = run_json("subdivide", "--max-faces", "15000", "--out", tmp_path / "s.ply", cwd=tmp_path)
    assert s["budget_reached"] and jndmesh.Mesh.load(tmp_path / "s.ply").n_faces <= 15000
    simp = run_json("simplify", "--out", tmp_path / "simp.ply", cwd=tmp_path)
    assert simp["score"] <= 1.0 and jndmesh.Mesh.load(tmp_path / "simp.ply").n_faces == simp["faces"]
    # An output path without extension takes the input's format.
    plain = run_json("noise", "--mode", "uniform", "--beta", "0.001", "--out", tmp_path / "noisy", cwd=tmp_path)
    assert plain["out"].endswith("noisy.ply")
    (tmp_path / "noisy.ply").unlink()
    cal = run_json("noise", "--calibrate", "--mode", "uniform", cwd=tmp_path)
    assert cal["calibration"]["uniform"]["score"] == pytest.approx(1.0, rel=2e-4)
    # No temporary file is left behind.
    assert sorted(p.name for p in tmp_path.iterdir()) == ["n.ply", "q.obj", "q.png", "s.ply", "simp.ply"]


def test_scene_options_change_the_result_and_bad_ones_fail_cleanly(tmp_path):
    base = run_json("analyze", cwd=tmp_path)
    side = run_json("analyze", "--light", "dir:1,0,1", "--display", "1920x1080@24in", "--luminance", "100", cwd=tmp_path)
    assert side["global_luminance"] == pytest.approx(100.0) and side["visible"] != base["visible"]
    for bad in (["--light", "sun:1,2,3"], ["--display", "big"], ["--energy", "-1"]):
        r = run_module("analyze", *bad, cwd=tmp_path)
        assert r.returncode == 1 and "error" in r.stderr and "Traceback" not in r.stderr
    r = run_module("noise", "--mode", "all", cwd=tmp_path)
    assert r.returncode == 1 and "--calibrate" in r.stderr


def test_ply_outputs_keep_geometry_and_carry_the_results(tmp_path, sample_mesh):
    trimesh = pytest.importorskip("trimesh")
    info = run_json("analyze", "--ply", tmp_path / "a.ply", "--npz", tmp_path / "a.npz", cwd=tmp_path)
    a = jndmesh.analyze(sample_mesh)
    back = jndmesh.Mesh.load(tmp_path / "a.ply")  # geometry unchanged
    np.testing.assert_array_equal(back.vertices, sample_mesh.vertices)
    np.testing.assert_array_equal(back.faces, sample_mesh.faces)
    raw = trimesh.load(tmp_path / "a.ply", process=False).metadata["_ply_raw"]["face"]["data"]
    np.testing.assert_allclose(raw["contrast"], np.asarray(a.contrast, dtype=np.float32))
    np.testing.assert_allclose(raw["quality"], np.asarray(a.normalized_contrast, dtype=np.float32))  # MeshLab's scalar
    assert {"red", "green", "blue"} <= set(raw.dtype.names)
    with np.load(tmp_path / "a.npz") as z:
        np.testing.assert_array_equal(z["regularity"], a.regularity)
    run_json("jnd", "--ply", tmp_path / "j.ply", cwd=tmp_path)
    vraw = trimesh.load(tmp_path / "j.ply", process=False).metadata["_ply_raw"]["vertex"]["data"]
    np.testing.assert_allclose(vraw["jnd"], np.asarray(jndmesh.jnd(sample_mesh).threshold, dtype=np.float32))
    assert info["ply"].endswith("a.ply")


def test_render_and_csf_commands_write_pictures(tmp_path):
    from PIL import Image

    run_json("render", "--out", tmp_path / "s.png", "--width", "320", "--height", "240", cwd=tmp_path)
    assert Image.open(tmp_path / "s.png").size == (320, 240)
    info = run_json("render", "--values", "jnd", "--out", tmp_path / "j.png", "--width", "320", "--height", "240", cwd=tmp_path)
    assert info["width"] > 320  # the colour bar
    c = run_json("csf", "--out", tmp_path / "c.png", "--masking", tmp_path / "m.png", cwd=tmp_path)
    assert c["peak_sensitivity"] == pytest.approx(jndmesh.csf_peak(300.0)[1])
    assert Image.open(tmp_path / "c.png").size[0] > 100 and (tmp_path / "m.png").is_file()


def test_debug_after_the_command_and_every_option_documented(tmp_path):
    r = run_module("analyze", "--luminance", "-5", "--debug", cwd=tmp_path)
    assert r.returncode != 0 and "Traceback" in r.stderr  # --debug after the command shows the traceback
    r = run_module("analyze", "--luminance", "-5", cwd=tmp_path)
    assert r.returncode == 1 and "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1
    from jndmesh.cli import build_parser
    import argparse

    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for name, command in sub.choices.items():
        for action in command._actions:
            if action.option_strings and action.dest != "help":
                assert action.help, (name, action.option_strings)
        text = command.format_help()
        assert "(default:" in text or name == "csf", name


def test_an_unwritable_output_is_named_by_the_path_asked_for(tmp_path):
    blocked = tmp_path / "file"
    blocked.write_text("not a folder")
    target = blocked / "out.png"
    r = run_module("render", "--out", target, cwd=tmp_path)
    assert r.returncode == 1
    assert str(target) in r.stderr and ".jndmesh-tmp" not in r.stderr, r.stderr


def test_subdivide_keeps_its_result(tmp_path):
    info = run_json("subdivide", "--max-faces", "12000", cwd=tmp_path)
    assert info["out"] == "spot_2930_subdivided.ply"
    out = jndmesh.Mesh.load(tmp_path / info["out"])
    assert out.n_faces == info["faces_per_round"][-1] > 5856
