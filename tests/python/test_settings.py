"""One settings object (issue #21): JndSettings' defaults are C++'s, keywords build one, and every CLI
command hands --tau, --dark-faces, --unseen-faces and the light options to the JND it runs."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import jndmesh
from jndmesh import JndSettings, _core
from jndmesh.cli import main
from jndmesh.quantization import DEFAULT_SETTINGS as QUANTIZATION_SETTINGS


def test_python_defaults_are_the_cores_for_every_setting():
    assert JndSettings().to_dict() == dict(_core.jnd_defaults)
    assert {f.name for f in dataclasses.fields(JndSettings)} == set(_core.jnd_defaults)
    band, hemi = _core.light_set_defaults["band"], _core.light_set_defaults["hemisphere"]
    assert jndmesh.GrazingBandLights().to_dict() == band
    assert jndmesh.HemisphereLights().to_dict() == hemi
    # The values MODEL_NOTES §7 gives (so that a changed C++ default shows here too).
    assert (JndSettings().tau, JndSettings().scan_start, JndSettings().scan_end, JndSettings().bisection_tolerance) == \
        (0.95, 1e-6, 0.1, 1e-4)
    assert (band["n"], band["lo"], band["hi"]) == (64, 0.80, 0.85)
    assert dict(jndmesh.jnd_defaults) == JndSettings().to_dict()


def test_keywords_replace_fields_and_none_keeps_them():
    s = JndSettings(tau=0.9, lights=jndmesh.GrazingBandLights(n=8))
    assert s.replace(tau=None, dark_faces=None) is s
    assert s.replace(dark_faces="ignore") == dataclasses.replace(s, dark_faces="ignore")
    assert s.replace(lights="scene").lights is None
    assert JndSettings.from_dict(s.to_dict()) == s
    with pytest.raises(jndmesh.InputError, match="tau must be in"):
        s.replace(tau=1.0).check()


def test_settings_and_keywords_give_the_same_profile(sample_mesh):
    s = JndSettings(tau=0.8, dark_faces="ignore", lights=jndmesh.GrazingBandLights(n=4))
    a = jndmesh.jnd(sample_mesh, settings=s)
    b = jndmesh.jnd(sample_mesh, tau=0.8, dark_faces="ignore", lights=jndmesh.GrazingBandLights(n=4))
    c = jndmesh.jnd(sample_mesh, settings=JndSettings(tau=0.8), dark_faces="ignore", lights=jndmesh.GrazingBandLights(n=4))
    np.testing.assert_array_equal(a.threshold, b.threshold)
    np.testing.assert_array_equal(a.threshold, c.threshold)
    assert a.tau == 0.8


class _Stop(jndmesh.Error):
    """Raised by the spy once it has seen the settings: the command need not finish."""


@pytest.fixture
def spy(monkeypatch):
    """Every JND the library runs goes through _core.jnd_many; record its settings."""
    seen = []
    original = _core.jnd_many

    def record(mesh, scene, fields, settings, progress, vertices, stop=True):
        seen.append(JndSettings.from_dict(settings))
        if stop:
            raise _Stop("seen")
        return original(mesh, scene, fields, settings, progress, vertices)

    def record_visibility(mesh, displaced, scene, settings, p, progress):
        seen.append(JndSettings.from_dict(settings))
        raise _Stop("seen")

    monkeypatch.setattr(_core, "jnd_many", record)
    monkeypatch.setattr(_core, "visibility", record_visibility)
    return seen


def _distorted(tmp_path, sample_mesh):
    V = np.asarray(sample_mesh.vertices) + 1e-4 * np.asarray(sample_mesh.vertex_normals)
    p = tmp_path / "d.ply"
    jndmesh.Mesh(V, sample_mesh.faces).save(p)
    return str(p)


COMMANDS = {
    "jnd": lambda t: ["jnd"],
    "visibility": lambda t: ["visibility", t["sample"], t["distorted"]],
    "noise": lambda t: ["noise", "--mode", "jnd"],
    "noise --calibrate": lambda t: ["noise", "--calibrate"],
    "quantize": lambda t: ["quantize"],
    "quantize --bits": lambda t: ["quantize", "--bits", "12"],
    "simplify": lambda t: ["simplify"],
    "render --values jnd": lambda t: ["render", "--values", "jnd", "--out", t["png"]],
    "batch quantize": lambda t: ["batch", t["sample"], "--task", "quantize", "--out", t["out"], "--workers", "1"],
    "batch jnd": lambda t: ["batch", t["sample"], "--task", "jnd", "--out", t["out"], "--workers", "1"],
}
QUANTIZING = {"quantize", "quantize --bits", "batch quantize"}


@pytest.mark.parametrize("command", COMMANDS)
def test_every_cli_command_hands_its_jnd_options_to_the_jnd(command, spy, tmp_path, sample_mesh, capsys):
    """--tau and --dark-faces were ignored by quantize, simplify, noise and render --values jnd (the
    --bits path of quantize hard-coded tau 0.95); no test mentioned either flag."""
    t = {"sample": str(jndmesh.data.sample_mesh_path()), "distorted": _distorted(tmp_path, sample_mesh),
         "png": str(tmp_path / "m.png"), "out": str(tmp_path / "out")}
    default = QUANTIZATION_SETTINGS if command in QUANTIZING else JndSettings()
    main(COMMANDS[command](t))
    assert spy and spy[-1] == default, (command, spy)
    spy.clear()
    main(COMMANDS[command](t) + ["--tau", "0.6", "--dark-faces", "ignore", "--unseen-faces", "count",
                                 "--lights", "hemisphere", "--n-lights", "5"])
    assert spy and spy[-1] == JndSettings(tau=0.6, dark_faces="ignore", unseen_faces="count",
                                          lights=jndmesh.HemisphereLights(n=5), search=default.search), (command, spy)
    capsys.readouterr()


def test_cli_jnd_with_tau_and_dark_faces_gives_the_librarys_thresholds(tmp_path, sample_mesh):
    out = tmp_path / "j.npz"
    assert main(["jnd", "--tau", "0.6", "--dark-faces", "ignore", "--npz", str(out), "--json"]) == 0
    want = jndmesh.jnd(sample_mesh, tau=0.6, dark_faces="ignore").threshold
    with np.load(out) as z:
        np.testing.assert_array_equal(z["threshold"], want)
        assert not np.array_equal(z["threshold"], jndmesh.jnd(sample_mesh).threshold)  # the flags do something


def test_cli_n_lights_without_a_light_set_is_one_line(capsys):
    assert main(["jnd", "--n-lights", "8"]) == 1
    assert "--n-lights needs a light set" in capsys.readouterr().err
