"""Regressions for what a review of the model and its inputs found: each case once gave a wrong
number, a NaN, an untyped error or a crash."""

from __future__ import annotations

import os
import stat

import numpy as np
import pytest

import jndmesh


def dense_shading_range(N, P, light, n=120):
    """Brute force: cosines of a point light over a barycentric grid of one face."""
    i, j = np.meshgrid(np.arange(n + 1), np.arange(n + 1), indexing="ij")
    keep = i + j <= n
    B = np.stack([i[keep], j[keep], n - i[keep] - j[keep]], axis=1) / n
    nrm = B @ N.T
    x = B @ P.T
    l = light - x
    cos = np.einsum("ij,ij->i", nrm, l) / (np.linalg.norm(nrm, axis=1) * np.linalg.norm(l, axis=1))
    y = np.maximum(cos, 0)
    return y.max(), y.min()


def test_point_light_just_above_a_face_finds_the_bright_spot(sample_mesh):
    """A light 0.05-0.2 edge lengths above a face makes a narrow bright spot that a coarse interior
    grid misses (the error was up to 0.32 in contrast)."""
    V, F = np.asarray(sample_mesh.vertices), np.asarray(sample_mesh.faces)
    VN, FN = np.asarray(sample_mesh.vertex_normals), np.asarray(sample_mesh.face_normals)
    worst = 0.0
    for f in range(0, sample_mesh.n_faces, 251):
        P = V[F[f]]
        edge = np.linalg.norm(P[1] - P[0])
        for h in (0.05, 0.2):
            light = P.mean(0) + 0.3 * (P[0] - P.mean(0)) + h * edge * FN[f]
            e = jndmesh._core.extremes(VN[F[f]].T, light, "point", P.T)
            y_max, y_min = dense_shading_range(VN[F[f]], P, light)
            assert y_max <= e["y_max"] + 1e-9
            worst = max(worst, y_max - e["y_max"])
    assert worst < 1e-4


def test_csf_underflows_to_zero_instead_of_nan(sample_mesh):
    assert jndmesh.csf(2100.0, 100.0) == 0.0  # exp(B f) overflowed here
    for scene in (jndmesh.Scene(viewer=jndmesh.Viewer(distance_cm=10000)),
                  jndmesh.Scene(light=jndmesh.DirectionalLight(energy=1e-8))):
        r = jndmesh.analyze(sample_mesh, scene)
        lit = np.asarray(r.contrast) > 0
        assert not np.isnan(r.contrast_threshold[lit]).any()
        assert not np.isnan(r.normalized_contrast).any()
    # Darker than 1e-6 cd/m² the CSF vanishes: such a scene is refused (issue #20), not answered
    # "invisible everywhere".
    with pytest.raises(jndmesh.InputError, match="global luminance"):
        jndmesh.Scene(light=jndmesh.DirectionalLight(energy=1e-15))


@pytest.mark.parametrize("call", [
    lambda: jndmesh.csf(3.0, 0.0),
    lambda: jndmesh.csf(3.0, np.nan),
    lambda: jndmesh.csf(-1.0, 100.0),
    lambda: jndmesh.csf_peak(0.0),
    lambda: jndmesh.masking_slope(-1.0),
    lambda: jndmesh.threshold(0.1, 3.0, -5.0, 0.01),
    lambda: jndmesh.detection_probability(0.0, 0.0),
    lambda: jndmesh._core.extremes(np.eye(3), np.array([0, 0, 1.0]), "point"),
    lambda: jndmesh._core.extremes(np.zeros((3, 3)), np.array([0, 0, 1.0])),
])
def test_model_functions_reject_out_of_domain_input(call):
    with pytest.raises(jndmesh.InputError):
        call()


def test_extremes_normalizes_its_normals():
    N = np.array([[0.2, 0, 1], [-0.1, 0.2, 1], [-0.1, -0.2, 1]]).T
    a = jndmesh._core.extremes(N * 3.0, np.array([0, 0, 1.0]))
    b = jndmesh._core.extremes(N / np.linalg.norm(N, axis=0), np.array([0, 0, 1.0]))
    assert a["y_max"] == pytest.approx(b["y_max"], abs=1e-15)
    assert a["y_min"] <= a["y_max"] <= 1.0


@pytest.mark.parametrize("scene, field", [
    ({"display": {"width_px": 1600.5}}, "display.width_px"),
    ({"display": {"width_px": 2**40}}, "display.width_px"),
    ({"viewer": {"distance_cm": "50"}}, "viewer.distance_cm"),
    ({"camera": {"viewport_height_px": 2**31}}, "camera.viewport_height_px"),
    ({"display": [1, 2]}, r"\[display\] must be a table"),
    ({"light": [0, 0, 1]}, r"\[light\] must be a table"),
    ({"cell_bands": 2.5}, "cell_bands"),
    ({"csf": {"a0": float("nan")}}, "csf parameters"),
    ({"masking": {"gamma": float("inf")}}, "masking parameters"),
    ({"masking": {"gamma": 0.0}}, "masking slope range"),
    ({"masking": {"delta": 1.0}}, "masking slope range"),
    ({"flat_csf": {"f0": 0.0}}, "flat_csf parameters"),
    ({"psychometric": {"exponent": float("inf")}}, "psychometric exponent"),
])
def test_bad_scene_values_raise_input_error_naming_the_field(scene, field):
    with pytest.raises(jndmesh.InputError, match=field):
        jndmesh._core.validate_scene(scene)


def test_bad_scene_file_gives_a_clean_cli_error(tmp_path):
    import subprocess
    import sys

    (tmp_path / "bad.json").write_text('{"viewer": {"distance_cm": "far"}}')
    proc = subprocess.run([sys.executable, "-m", "jndmesh", "analyze", "--config", str(tmp_path / "bad.json")],
                          capture_output=True, text=True)
    assert proc.returncode == 1
    assert "viewer.distance_cm" in proc.stderr and "Traceback" not in proc.stderr


def test_absurd_thread_counts_are_rejected(restore_threads):
    with pytest.raises(jndmesh.InputError, match="threads"):
        jndmesh.set_num_threads(2**31 - 1)


# 1e140 passed the old bound (1e150) and analyzed to NaN everywhere: squared areas are fourth powers.
@pytest.mark.parametrize("scale, message", [(1e155, "beyond 1e75"), (1e80, "beyond 1e75"), (1e-170, "spans less than 1e-75"),
                                            (1e-80, "spans less than 1e-75")])
def test_coordinates_whose_squares_leave_double_range_are_rejected(tetrahedron, scale, message):
    V, F = tetrahedron
    with pytest.raises(jndmesh.InputError, match=message):
        jndmesh.Mesh(V * scale, F)


@pytest.mark.parametrize("scale", [1e30, 1e-9])
def test_huge_and_tiny_meshes_work(tetrahedron, scale):
    V, F = tetrahedron
    m = jndmesh.Mesh(V * scale, F)
    assert np.all(np.isfinite(m.vertex_normals))
    np.testing.assert_allclose(m.face_normals[3], np.ones(3) / np.sqrt(3), atol=1e-15)
    r = jndmesh.analyze(m)
    assert np.all(np.isfinite(r.contrast)) and r.n_degenerate == 0


def test_ascii_stl_with_nan_is_rejected(tmp_path):
    facet = "facet normal 0 0 1\n outer loop\n  vertex {} 0 0\n  vertex 1 0 0\n  vertex 0 1 0\n endloop\nendfacet\n"
    (tmp_path / "nan.stl").write_text("solid t\n" + facet.format("0") + facet.format("nan") + "endsolid t\n")
    with pytest.raises(jndmesh.InputError, match="non-finite coordinate 'nan'"):
        jndmesh.Mesh.load(tmp_path / "nan.stl")


def test_point_light_at_the_centre_is_capped_with_a_warning(sample_mesh):
    lo, hi = sample_mesh.bounds
    scene = jndmesh.Scene(light=jndmesh.PointLight(position=tuple((lo + hi) / 2), energy=1e-3))
    with pytest.warns(RuntimeWarning, match="capped"):
        r = jndmesh.analyze(sample_mesh, scene)
    assert r.energy_capped and r.effective_energy == 1.0


def test_saved_scene_files_have_ordinary_permissions(tmp_path):
    jndmesh.Scene().save(tmp_path / "s.toml")
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE((tmp_path / "s.toml").stat().st_mode) == 0o666 & ~umask


def test_point_light_defaults_come_from_the_core():
    d = jndmesh._core.point_light_defaults()
    assert jndmesh.PointLight().position == tuple(d["position"])
    assert jndmesh.PointLight().energy == d["energy"]


TEXT_FACE_CASES = {
    "cut.off": ("OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2\n",
                jndmesh.MeshIOError, "face 3 declares 3 corners but gives 2"),
    "missing.off": ("OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n",
                    jndmesh.MeshIOError, "truncated: face 3 is missing"),
    "float.off": ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2.5\n", jndmesh.InputError, "'2.5', not an integer"),
    "cut.ply": ("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n",
                jndmesh.MeshIOError, "face 0 declares 3 values in its list .vertex_indices. but gives 2"),
    "junk.obj": ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3 extra\n", jndmesh.InputError, "'extra', not an integer"),
}


@pytest.mark.parametrize("name", TEXT_FACE_CASES)
def test_cut_or_malformed_face_lines_are_reported(tmp_path, name):
    text, exc, message = TEXT_FACE_CASES[name]
    (tmp_path / name).write_text(text)
    with pytest.raises(exc, match=message):
        jndmesh.Mesh.load(tmp_path / name)


def test_malformed_om_file_that_aborted_openmesh_is_an_io_error(tmp_path):
    # Found by fuzzing (fuzz/regressions/read_mesh/om_reader_assert): OpenMesh's OM reader asserts on it;
    # jndmesh reads OM files in a child process, so the abort becomes a MeshIOError, not a crash.
    from pathlib import Path

    data = (Path(__file__).resolve().parents[2] / "fuzz" / "regressions" / "read_mesh" / "om_reader_assert").read_bytes()
    path = tmp_path / "bad.om"
    path.write_bytes(data[1:])  # the first byte chose the format
    with pytest.raises(jndmesh.MeshIOError, match="bad.om"):
        jndmesh.Mesh.load(path)
    good = tmp_path / "good.om"
    jndmesh.Mesh.load(jndmesh.data.sample_mesh_path()).save(good)
    assert jndmesh.Mesh.load(good).n_faces == 5856
