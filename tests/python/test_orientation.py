"""Which way a mesh's faces point (jndmesh.orientation): the signed volume against analytic volumes,
orient_outward against the shared meshes whose winding LICENSES.md documents, and the warning of the
applications whose answer depends on the winding (the scene's light, the camera-facing test)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import jndmesh
from test_paper import icosphere


def cube(size=2.0, centre=(0.0, 0.0, 0.0)):
    """An axis-aligned cube, wound outwards: 12 triangles, volume size³."""
    V = (np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float) - 0.5) * size + centre
    F = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                  [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]], dtype=np.int32)
    return V, F


def reversed_winding(V, F):
    return jndmesh.Mesh(V, np.asarray(F)[:, [0, 2, 1]].copy())


def test_signed_volume_is_the_volume():
    V, F = cube(2.0, centre=(5.0, -3.0, 7.0))  # away from the origin: taken about the centroid
    assert jndmesh.signed_volume((V, F)) == pytest.approx(8.0, rel=1e-12)
    assert jndmesh.signed_volume(reversed_winding(V, F)) == pytest.approx(-8.0, rel=1e-12)
    # The icosphere's volume tends to 4π/3 from below (an inscribed polyhedron): within 1 % at level 4.
    S, T = icosphere(4)
    assert 0.99 * 4 * np.pi / 3 < jndmesh.signed_volume((S, T)) < 4 * np.pi / 3
    assert not jndmesh.points_inward((S, T)) and jndmesh.points_inward(reversed_winding(S, T))


@pytest.mark.parametrize("name,inward", [("bunny_35947.ply", True), ("horse_48485.ply", True),
                                         ("feline_49864.ply", False), ("lion_vase_2502.ply", False),
                                         ("sample", False)])
def test_shared_meshes_winding(real_mesh, name, inward):
    """LICENSES.md: bunny_35947 (open, five holes) and horse_48485 point inwards, the others outwards."""
    mesh = real_mesh(name)
    assert jndmesh.points_inward(mesh) is inward
    out = jndmesh.orient_outward(mesh)
    assert not jndmesh.points_inward(out)
    if not inward:
        assert out is mesh
        return
    F, G = np.asarray(mesh.faces), np.asarray(out.faces)
    np.testing.assert_array_equal(G, F[:, [0, 2, 1]])  # every face reversed, its first corner kept
    np.testing.assert_array_equal(out.vertices, mesh.vertices)
    # Independent of the volume: most vertex normals now point away from the centroid (90 % of the
    # bunny's, 82 % of the horse's: its legs and neck face each other; LICENSES.md: 90 % pointed towards it).
    V = np.asarray(out.vertices)
    away = np.einsum("ij,ij->i", np.asarray(out.vertex_normals), V - V.mean(axis=0)) > 0
    used = np.isin(np.arange(len(V)), G)
    assert away[used].mean() > 0.75


def test_orient_outward_turns_each_component():
    """Two cubes, one wound inwards: only that one's faces are reversed."""
    A, FA = cube(1.0, centre=(-3.0, 0.0, 0.0))
    B, FB = cube(1.0, centre=(3.0, 0.0, 0.0))
    V = np.vstack([A, B])
    F = np.vstack([FA, FB[:, [0, 2, 1]] + len(A)])
    out = jndmesh.orient_outward((V, F))
    G = np.asarray(out.faces)
    np.testing.assert_array_equal(G[:12], FA)
    np.testing.assert_array_equal(G[12:], FB + len(A))
    assert jndmesh.signed_volume(out) == pytest.approx(2.0, rel=1e-12)


def test_the_applications_warn_on_an_inward_mesh():
    S, T = icosphere(2)
    inward, outward = reversed_winding(S, T), jndmesh.Mesh(S, T)
    q = jndmesh.quantization_grid(inward).quantize(np.asarray(inward.vertices), 8)
    calls = {
        "select_quantization": lambda m, **kw: jndmesh.select_quantization(m, bits=[8], **kw),
        "visibility": lambda m, **kw: jndmesh.visibility(m, q, probabilities=False, **kw),
        "adaptive_subdivide": lambda m, **kw: jndmesh.adaptive_subdivide(m, max_rounds=1, **kw),
    }
    for what, call in calls.items():
        with pytest.warns(jndmesh.InwardFacesWarning, match=f"{what}: the mesh's faces point inwards"):
            call(inward)
        with warnings.catch_warnings():
            warnings.simplefilter("error", jndmesh.InwardFacesWarning)
            call(outward)
    # The light-independent JND with every face counted reads no winding: no warning.
    with warnings.catch_warnings():
        warnings.simplefilter("error", jndmesh.InwardFacesWarning)
        jndmesh.select_quantization(inward, bits=[8], lights=jndmesh.GrazingBandLights(n=4), unseen_faces="count")
        jndmesh.visibility(inward, q, probabilities=False, lights=jndmesh.GrazingBandLights(n=4))


def test_an_application_that_runs_others_warns_once(tmp_path):
    """encode_draco runs select_quantization and visibility, quantize_gltf runs visibility: one warning,
    naming the call made (they gave one from each call inside, naming those)."""
    pytest.importorskip("DracoPy")
    S, T = icosphere(2)
    inward = reversed_winding(S, T)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        jndmesh.encode_draco(inward, tmp_path / "in.drc", levels=range(6, 13))
    names = [str(w.message).split(":")[0] for w in caught if issubclass(w.category, jndmesh.InwardFacesWarning)]
    assert names == ["encode_draco"]
    pytest.importorskip("pygltflib")
    trimesh = pytest.importorskip("trimesh")
    glb = tmp_path / "in.glb"
    trimesh.Trimesh(np.asarray(inward.vertices), np.asarray(inward.faces), process=False).export(glb)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        jndmesh.gltf.quantize_gltf(glb, tmp_path / "out.glb", levels=range(6, 13))
    names = [str(w.message).split(":")[0] for w in caught if issubclass(w.category, jndmesh.InwardFacesWarning)]
    assert names == ["quantize_gltf"]
    # The others whose thresholds read the winding, two of which verify with visibility: simplify (once
    # per attempt) and calibrate_noise (per mode); inject_noise's JND mode; and not its other modes.
    for what, call in (("simplify", lambda: jndmesh.simplify(inward, max_attempts=3)),
                       ("calibrate_noise", lambda: jndmesh.calibrate_noise(inward, mode=("uniform", "jnd"))),
                       ("inject_noise", lambda: jndmesh.inject_noise(inward, "jnd")),
                       (None, lambda: jndmesh.inject_noise(inward, "uniform", beta=1e-3)),
                       (None, lambda: jndmesh.inject_noise(inward, "jnd", lights=jndmesh.GrazingBandLights(n=4)))):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            call()
        names = [str(w.message).split(":")[0] for w in caught if issubclass(w.category, jndmesh.InwardFacesWarning)]
        assert names == ([what] if what else [])
    # And the context is restored: a later call warns again.
    with pytest.warns(jndmesh.InwardFacesWarning, match="select_quantization"):
        jndmesh.select_quantization(inward, bits=[8])


def test_inward_winding_changes_the_answer():
    """Why the warning: under the scene's light an inward sphere is its inside, lit from behind, and its
    score is not the outward sphere's."""
    S, T = icosphere(3)
    inward, outward = reversed_winding(S, T), jndmesh.Mesh(S, T)
    q = jndmesh.quantization_grid(outward).quantize(S, 7)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", jndmesh.InwardFacesWarning)
        a = jndmesh.visibility(inward, q, probabilities=False, unseen_faces="ignore").score
    b = jndmesh.visibility(outward, q, probabilities=False, unseen_faces="ignore").score
    c = jndmesh.visibility(jndmesh.orient_outward(inward), q, probabilities=False, unseen_faces="ignore").score
    assert c == b and abs(a / b - 1) > 0.1


def test_cli_quantize_with_draco_warns_once(tmp_path):
    """``quantize --draco`` runs select_quantization, then encode_draco at its level: one warning."""
    import subprocess
    import sys

    pytest.importorskip("DracoPy")
    S, T = icosphere(2)
    path = tmp_path / "inward.ply"
    reversed_winding(S, T).save(str(path))
    r = subprocess.run([sys.executable, "-W", "always", "-m", "jndmesh", "quantize", str(path), "--json", "--draco",
                        str(tmp_path / "out.drc")], capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert r.returncode == 0, r.stderr
    assert r.stderr.count("InwardFacesWarning") == 1 and "select_quantization:" in r.stderr


def test_cli_orient_outward(tmp_path):
    """``--orient-outward`` gives the outward mesh's level; without it the inward file's run warns."""
    import json
    import subprocess
    import sys

    S, T = icosphere(3)
    path = tmp_path / "inward.ply"
    reversed_winding(S, T).save(str(path))

    def quantize(*extra):
        r = subprocess.run([sys.executable, "-m", "jndmesh", "quantize", str(path), "--json", *extra],
                           capture_output=True, text=True, cwd=tmp_path, timeout=300)
        assert r.returncode == 0, r.stderr
        return json.loads(r.stdout), r.stderr

    plain, warned = quantize()
    fixed, quiet = quantize("--orient-outward")
    assert "InwardFacesWarning" in warned and "--orient-outward" in warned
    assert "InwardFacesWarning" not in quiet
    expected = jndmesh.select_quantization(jndmesh.orient_outward(jndmesh.Mesh.load(str(path))))  # float32 PLY
    assert fixed["bits"] == expected.bits and fixed["scores"] == {str(b): s for b, s in expected.scores.items()}
    # The one-level path (--bits) warns alike, and scores the level as select_quantization does.
    level, warned = quantize("--bits", "7")
    fixed, quiet = quantize("--bits", "7", "--orient-outward")
    assert "InwardFacesWarning" in warned and "InwardFacesWarning" not in quiet
    outward = jndmesh.orient_outward(jndmesh.Mesh.load(str(path)))
    assert fixed["score"] == jndmesh.select_quantization(outward, bits=[7]).scores[7] != level["score"]


def test_orientation_takes_every_mesh_kind(tmp_path):
    """The functions take any MeshLike (a pair, a path) and name what is not one."""
    V, F = cube(1.0)
    path = tmp_path / "cube.ply"
    reversed_winding(V, F).save(str(path))
    assert jndmesh.points_inward(path) and jndmesh.signed_volume(str(path)) == pytest.approx(-1.0, rel=1e-6)
    np.testing.assert_array_equal(jndmesh.orient_outward((V, F[:, [0, 2, 1]])).faces, F)
    for bad in (None, 3.0, np.zeros((4, 3))):
        for fn in (jndmesh.signed_volume, jndmesh.points_inward, jndmesh.orient_outward):
            with pytest.raises(jndmesh.InputError, match="mesh must be"):
                fn(bad)
