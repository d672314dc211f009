"""jndmesh.Scene: the paper's defaults (MODEL_NOTES §3-8, written out here, not read from the
library), keyword construction, validation, normalization of the light direction, dict / JSON / TOML
round trips through files, reprs, unknown keys, and the effective light energy (MODEL_NOTES §4)."""

from __future__ import annotations

import json
import math
import warnings

import numpy as np
import pytest

import jndmesh
try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11
    import tomli as tomllib

from jndmesh import Camera, DirectionalLight, Display, InputError, Masking, PointLight, Scene, Viewer

# MODEL_NOTES' values, except the display's black level: 2.0 cd/m², fitted on the paper's Fig. 10a
# (MODEL_NOTES said 0.3), and scaled with the light's energy (MODEL_NOTES: a fixed display black);
# docs/model.md, "Agreement with the paper", decisions 3 and 6.
NOTES_DEFAULTS = {
    "display": {"width_px": 1600, "height_px": 1200, "diagonal_in": 20.0, "peak_luminance": 300.0,
                "black_luminance": 2.0, "black_scaling": "with_light"},
    "viewer": {"distance_cm": 50.0},
    "camera": {"position": None, "fov_deg": 60.0, "viewport_height_px": None},
    "light": {"type": "directional", "direction": [0.0, 0.0, 1.0], "energy": 1.0},
    "shading": "smooth",
    "cell_bands": 4,
    "method": "exact",
    "f_min": 0.5,
    "regularity_frequency": 3.5,
    "csf": {"a0": 125.42, "a1": 0.09, "b0": 0.343, "b1": 0.17, "c": 0.19},
    "masking": {"k1": 0.015, "k2": 392.5, "b": 4.0, "gamma": 0.63, "delta": -0.23, "beta": -0.12,
                "epsilon": -3.5, "log_base": "e", "min_regularity": 0.0},
    "psychometric": {"exponent": 3.5},
    "flat_csf": {"a": -15.13, "f0": 0.0096, "p": 0.64},
    "flat_masking": {"k1": 0.0078, "k2": 88.29, "s": 1.0, "b": 4.207},
}


def test_defaults_are_the_model_notes_values():
    assert Scene().to_dict() == NOTES_DEFAULTS
    s = Scene()
    assert s.display.width_px == 1600 and s.display.height_px == 1200
    assert s.display.diagonal_in == 20 and s.display.peak_luminance == 300 and s.display.black_luminance == 2.0
    assert s.viewer.distance_cm == 50 and s.camera.fov_deg == 60 and s.camera.position is None
    assert isinstance(s.light, DirectionalLight) and s.light.direction == (0.0, 0.0, 1.0) and s.light.energy == 1
    assert s.psychometric.exponent == 3.5 and s.masking.log_base == "e"


def test_default_scene_and_none_give_identical_results(sample_mesh):
    a, b = jndmesh.analyze(sample_mesh), jndmesh.analyze(sample_mesh, Scene())
    for name in ("contrast", "frequency", "regularity", "contrast_threshold"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))


def test_keyword_construction():
    s = Scene(
        display=Display(width_px=1920, height_px=1080, diagonal_in=24, peak_luminance=250, black_luminance=0.1,
                        black_scaling="fixed"),
        viewer=Viewer(distance_cm=70),
        camera=Camera(position=(0, 0, 3), fov_deg=45, viewport_height_px=800),
        light=PointLight(position=(1, 2, 3), energy=0.5),
        shading="cell", cell_bands=6, method="gnomonic", f_min=1.0, regularity_frequency=4.0,
        masking=Masking(log_base="10"),
    )
    d = s.to_dict()
    assert d["display"] == {"width_px": 1920, "height_px": 1080, "diagonal_in": 24, "peak_luminance": 250,
                            "black_luminance": 0.1, "black_scaling": "fixed"}
    assert tuple(d["camera"]["position"]) == (0.0, 0.0, 3.0)
    assert (d["camera"]["fov_deg"], d["camera"]["viewport_height_px"]) == (45, 800)
    assert d["light"] == {"type": "point", "position": [1.0, 2.0, 3.0], "energy": 0.5}
    assert (d["shading"], d["cell_bands"], d["method"], d["f_min"], d["regularity_frequency"]) == ("cell", 6, "gnomonic", 1.0, 4.0)
    assert d["masking"]["log_base"] == "10"
    # the C++ side reads the same values
    assert jndmesh._core.validate_scene(d)["display"]["width_px"] == 1920


BAD = {
    "negative viewer distance": lambda: Viewer(distance_cm=-1.0),
    "zero viewer distance": lambda: Viewer(distance_cm=0.0),
    "negative peak": lambda: Display(peak_luminance=-5.0),
    "negative black": lambda: Display(black_luminance=-0.1),
    "black == peak": lambda: Display(peak_luminance=100.0, black_luminance=100.0),
    "black > peak": lambda: Display(peak_luminance=100.0, black_luminance=150.0),
    "negative diagonal": lambda: Display(diagonal_in=-20.0),
    "zero resolution": lambda: Display(width_px=0),
    "zero direction": lambda: DirectionalLight(direction=(0.0, 0.0, 0.0)),
    "nan direction": lambda: DirectionalLight(direction=(math.nan, 0.0, 1.0)),
    "2-vector direction": lambda: DirectionalLight(direction=(0.0, 1.0)),
    "negative energy": lambda: DirectionalLight(energy=-1.0),
    "bad shading": lambda: Scene(shading="phong"),
    "bad method": lambda: Scene(method="fast"),
    "fov 0": lambda: Camera(fov_deg=0.0),
    "fov 180": lambda: Camera(fov_deg=180.0),
    "infinite camera": lambda: Camera(position=(math.inf, 0, 0)),
    "zero bands": lambda: Scene(cell_bands=0),
    "negative f_min": lambda: Scene(f_min=-0.5),
    "bad log base": lambda: Masking(log_base="2"),
    "bad black scaling": lambda: Display(black_scaling="proportional"),
    "black scaling not a name": lambda: Display(black_scaling=1),
    "dict: bad black scaling": lambda: Scene.from_dict({"display": {"black_scaling": "With_Light"}}),
    "negative min_regularity": lambda: Masking(min_regularity=-1e-5),
    "nan min_regularity": lambda: Masking(min_regularity=math.nan),
    "infinite min_regularity": lambda: Masking(min_regularity=math.inf),
    "dict: black >= peak": lambda: Scene.from_dict({"display": {"black_luminance": 400.0}}),
    "dict: negative distance": lambda: Scene.from_dict({"viewer": {"distance_cm": -3}}),
    "dict: zero direction": lambda: Scene.from_dict({"light": {"type": "directional", "direction": [0, 0, 0]}}),
    "dict: bad shading": lambda: Scene.from_dict({"shading": "toon"}),
}


@pytest.mark.parametrize("case", list(BAD))
def test_validation_errors(case):
    with pytest.raises(InputError) as info:
        BAD[case]()
    assert isinstance(info.value, ValueError)
    assert str(info.value)


def test_compiled_functions_validate_dict_scenes(sample_mesh):
    with pytest.raises(InputError):
        jndmesh.analyze(sample_mesh, {"viewer": {"distance_cm": -1}})
    with pytest.raises(InputError):
        jndmesh.csf(1.0, 100.0, {"display": {"peak_luminance": 0.0}})


def test_direction_normalized():
    assert DirectionalLight(direction=(0, 0, 5)).direction == (0.0, 0.0, 1.0)
    d = DirectionalLight(direction=(1, 2, 2)).direction
    assert d == pytest.approx((1 / 3, 2 / 3, 2 / 3), abs=1e-15)
    s = Scene.from_dict({"light": {"type": "directional", "direction": [0, 3, 4]}})
    assert s.light.direction == pytest.approx((0.0, 0.6, 0.8), abs=1e-15)


def test_unnormalized_direction_in_a_plain_dict_is_normalized_by_analyze(sample_mesh):
    """A dict straight to the compiled code: a light (0, 0, 7) must shade like (0, 0, 1)."""
    a = jndmesh.analyze(sample_mesh, {"light": {"type": "directional", "direction": [0, 0, 7]}})
    b = jndmesh.analyze(sample_mesh)
    np.testing.assert_allclose(a.contrast, b.contrast, rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(a.luminance_max, b.luminance_max, rtol=1e-13)


def custom_scene():
    return Scene(
        display=Display(width_px=2560, height_px=1440, diagonal_in=27.0, peak_luminance=400.0, black_luminance=0.2,
                        black_scaling="fixed"),
        viewer=Viewer(distance_cm=65.5),
        camera=Camera(position=(0.1, -0.2, 2.5), fov_deg=40.0, viewport_height_px=900),
        light=PointLight(position=(1.0, 2.0, 3.0), energy=0.75),
        shading="cell", cell_bands=5, method="gnomonic", f_min=0.75, regularity_frequency=3.0,
        masking=Masking(log_base="10", k1=0.02),
    )


@pytest.mark.parametrize("make", [Scene, custom_scene])
def test_dict_json_toml_round_trips(tmp_path, make):
    s = make()
    assert Scene.from_dict(s.to_dict()) == s
    assert Scene.from_json(s.to_json()) == s
    assert Scene.from_toml(s.to_toml()) == s
    assert json.loads(s.to_json()) == json.loads(json.dumps(s.to_dict()))
    toml = tomllib.loads(s.to_toml())
    assert toml["display"] == s.to_dict()["display"]
    for suffix in (".json", ".toml", ".JSON"):
        path = tmp_path / f"scene{suffix}"
        s.save(path)
        assert path.is_file()
        back = Scene.load(path)
        assert back == s
        assert back.to_dict() == s.to_dict()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scene.JSON", "scene.json", "scene.toml"]


def test_round_trip_of_a_partial_dict_fills_defaults():
    s = Scene.from_dict({"viewer": {"distance_cm": 80}, "shading": "flat"})
    d = s.to_dict()
    assert d["viewer"]["distance_cm"] == 80 and d["shading"] == "flat"
    expected = dict(NOTES_DEFAULTS, viewer={"distance_cm": 80.0}, shading="flat")
    assert d == expected


def test_save_load_errors(tmp_path):
    with pytest.raises(jndmesh.MeshIOError):
        Scene().save(tmp_path / "scene.yaml")
    with pytest.raises(jndmesh.MeshIOError):
        Scene.load(tmp_path / "missing.json")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(jndmesh.MeshIOError):
        Scene.load(bad)
    typo = tmp_path / "typo.toml"
    typo.write_text("[viewer]\ndistanse_cm = 40\n")
    with pytest.raises(InputError):
        Scene.load(typo)


def test_readable_repr():
    r = repr(Scene())
    assert r.startswith("Scene(")
    for piece in ("Display(width_px=1600, height_px=1200", "Viewer(distance_cm=50.0)", "fov_deg=60.0",
                  "DirectionalLight(direction=(0.0, 0.0, 1.0), energy=1.0)", "shading='smooth'", "method='exact'",
                  "BartenCSF(a0=125.42", "log_base='e'"):
        assert piece in r, piece
    assert "PointLight(position=(1.0, 2.0, 3.0), energy=0.5)" in repr(PointLight(position=(1, 2, 3), energy=0.5))


@pytest.mark.parametrize("bad", [
    {"viewer": {"distanse_cm": 40}},
    {"lights": {}},
    {"display": {"peak": 300}},
    {"light": {"type": "point", "direction": [0, 0, 1]}},
    {"light": {"type": "spot", "position": [0, 0, 1]}},
    {"masking": {"log": "e"}},
    {"display": {"black_scale": "fixed"}},
])
def test_unknown_keys_rejected(bad):
    with pytest.raises(InputError):
        Scene.from_dict(bad)
    with pytest.raises(InputError):
        jndmesh._core.validate_scene(bad)


# --------------------------------------------------------------------------------------------------
# effective energy and global luminance (MODEL_NOTES §4)
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("dist,energy", [(1.0, 0.9), (2.0, 1.0), (3.0, 2.0), (1.5, 0.3), (0.5, 1.0), (0.8, 0.5), (0.9, 2.0)])
def test_point_light_effective_energy(sample_mesh, dist, energy):
    mesh = sample_mesh
    lo, hi = mesh.bounds
    centre, D = 0.5 * (lo + hi), mesh.diagonal
    direction = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    pos = centre + dist * D * direction
    E_raw = energy * (D / np.linalg.norm(pos - centre)) ** 2
    assert E_raw == pytest.approx(energy / dist**2, rel=1e-12)
    scene = Scene(light=PointLight(position=tuple(pos), energy=energy))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        a = jndmesh.analyze(mesh, scene)
    assert a.effective_energy == pytest.approx(min(1.0, E_raw), rel=1e-12)
    assert a.energy_capped == (E_raw > 1.0)
    assert a.global_luminance == pytest.approx(300.0 * a.effective_energy, rel=1e-14)
    # displayed luminance uses E: L = L_black + L_peak E Y <= L_black + L_peak E
    assert a.luminance_max.max() <= a.black_luminance + 300.0 * a.effective_energy * (1 + 1e-12)
    assert a.black_luminance == pytest.approx(2.0 * a.effective_energy, rel=1e-15)
    # the same for the flat model
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        e = jndmesh.analyze(mesh, Scene(light=scene.light, shading="flat"))
    assert e.effective_energy == a.effective_energy and e.energy_capped == a.energy_capped
    assert e.global_luminance == a.global_luminance


def michelson_by_hand(mesh, black_over_lit_peak):
    """Each face's Michelson contrast from the default scene's unit shading at its extremes (the default
    display: 2.0 cd/m² black, 300 cd/m² peak, at E = 1), with relative black b (MODEL_NOTES §1)."""
    full = jndmesh.analyze(mesh)
    y_max = (np.asarray(full.luminance_max) - 2.0) / 300.0
    y_min = (np.asarray(full.luminance_min) - 2.0) / 300.0
    b = black_over_lit_peak
    return np.where(y_max > 0, (y_max - y_min) / (y_max + y_min + 2 * b), 0.0), y_max


@pytest.mark.parametrize("energy", [0.25, 0.6, 1.0])
def test_black_scaling_with_the_light_leaves_contrast_to_the_csf(sample_mesh, energy):
    """black_scaling='with_light' (the default): the displayed black is black_luminance x E, so the
    contrasts are the full light's at every energy and only the CSF's l = 300 E moves the thresholds;
    'fixed' keeps black_luminance cd/m² and is what MODEL_NOTES §1 wrote (c on the displayed luminances,
    with b = L_black / (L_peak E)). Checked by hand from the full light's unit shading."""
    light = DirectionalLight(energy=energy)
    full = jndmesh.analyze(sample_mesh)
    scaled = jndmesh.analyze(sample_mesh, Scene(light=light))
    fixed = jndmesh.analyze(sample_mesh, Scene(light=light, display=Display(black_scaling="fixed")))
    assert (scaled.black_luminance, fixed.black_luminance) == (pytest.approx(2.0 * energy, rel=1e-15), 2.0)
    np.testing.assert_array_equal(scaled.contrast, full.contrast)
    np.testing.assert_allclose(scaled.luminance_max, energy * np.asarray(full.luminance_max), rtol=1e-14)
    np.testing.assert_allclose(scaled.luminance_min, energy * np.asarray(full.luminance_min), rtol=1e-14)
    np.testing.assert_array_equal(scaled.frequency, full.frequency)
    np.testing.assert_array_equal(scaled.regularity, full.regularity)
    by_hand, y_max = michelson_by_hand(sample_mesh, 2.0 / (300.0 * energy))
    np.testing.assert_allclose(fixed.contrast, by_hand, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(fixed.luminance_max, 2.0 + 300.0 * energy * y_max, rtol=1e-12)
    lit = np.asarray(full.contrast) > 0
    if energy < 1:
        assert np.all(np.asarray(fixed.contrast)[lit] < np.asarray(full.contrast)[lit])
    expected = jndmesh.threshold(np.asarray(full.contrast)[lit], np.asarray(full.frequency)[lit],
                                 300.0 * energy, np.asarray(full.regularity)[lit])
    np.testing.assert_allclose(np.asarray(scaled.contrast_threshold)[lit], expected, rtol=1e-10)


@pytest.mark.parametrize("scaling", ["with_light", "fixed"])
@pytest.mark.parametrize("light", [DirectionalLight(energy=0.25), DirectionalLight(energy=2.0), "far point"])
def test_scene_luminance_is_the_analysis_s(sample_mesh, scaling, light):
    """_core.scene_luminance (what the pictures use) gives the analysis's E, l and displayed black: a point
    light's falloff and the cap at 1 included (2.0 cd/m² x E with the light, 2.0 fixed)."""
    if light == "far point":
        lo, hi = sample_mesh.bounds
        light = PointLight(position=tuple(0.5 * (lo + hi) + np.array([0.0, 0.0, 3.0 * sample_mesh.diagonal])))
    scene = Scene(light=light, display=Display(black_scaling=scaling))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        a = jndmesh.analyze(sample_mesh, scene)
    levels = jndmesh._core.scene_luminance(sample_mesh, scene.to_dict())
    assert levels == {"effective_energy": a.effective_energy, "energy_capped": a.energy_capped,
                      "global_luminance": a.global_luminance, "black_luminance": a.black_luminance}
    E = a.effective_energy
    assert E == pytest.approx({0.25: 0.25, 2.0: 1.0}.get(getattr(light, "energy", None), 1 / 9), rel=1e-12)
    assert a.black_luminance == pytest.approx(2.0 * E if scaling == "with_light" else 2.0, rel=1e-15)


def test_point_light_energy_is_unit_free(sample_mesh):
    """E depends on (D / d) only: scaling the mesh and the light position together keeps it."""
    V, F = np.asarray(sample_mesh.vertices), np.asarray(sample_mesh.faces)
    lo, hi = sample_mesh.bounds
    pos = 0.5 * (lo + hi) + 1.7 * sample_mesh.diagonal * np.array([0.0, 0.6, 0.8])
    a = jndmesh.analyze(sample_mesh, Scene(light=PointLight(position=tuple(pos))))
    big = jndmesh.Mesh(V * 100.0, F)
    b = jndmesh.analyze(big, Scene(light=PointLight(position=tuple(pos * 100.0))))
    assert b.effective_energy == pytest.approx(a.effective_energy, rel=1e-9)
    assert a.effective_energy == pytest.approx(1 / 1.7**2, rel=1e-9)
    np.testing.assert_allclose(b.contrast, a.contrast, rtol=1e-7, atol=1e-10)


@pytest.mark.parametrize("energy", [0.25, 0.5, 1.0, 1.5, 3.0])
def test_directional_light_energy(sample_mesh, energy):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        a = jndmesh.analyze(sample_mesh, Scene(light=DirectionalLight(energy=energy)))
    assert a.effective_energy == min(1.0, energy)
    assert a.energy_capped == (energy > 1.0)
    assert a.global_luminance == 300.0 * min(1.0, energy)
    # The default black follows the light: 2.0 cd/m² x E shown, the contrasts the full light's (decision 6).
    assert a.black_luminance == pytest.approx(2.0 * min(1.0, energy), rel=1e-15)
    np.testing.assert_allclose(a.contrast, michelson_by_hand(sample_mesh, 2.0 / 300.0)[0], rtol=1e-9, atol=1e-12)


def test_capping_the_energy_warns(sample_mesh):
    """MODEL_NOTES §4: E is capped at 1 'with a warning'."""
    with pytest.warns(Warning):
        a = jndmesh.analyze(sample_mesh, Scene(light=DirectionalLight(energy=2.0)))
    assert a.energy_capped


def test_camera_fit_places_the_camera_one_diagonal_above_the_centre(sample_mesh):
    cam = jndmesh.Camera(fov_deg=45).fit(sample_mesh)
    lo, hi = sample_mesh.bounds
    centre = (lo + hi) / 2
    assert cam.fov_deg == 45
    np.testing.assert_allclose(cam.position, centre + [0, 0, np.linalg.norm(hi - lo)], rtol=0, atol=1e-12)
    # An explicit camera at the fitted position gives the same analysis as the default fit.
    a = jndmesh.analyze(sample_mesh, jndmesh.Scene(camera=cam))
    b = jndmesh.analyze(sample_mesh, jndmesh.Scene(camera=jndmesh.Camera(fov_deg=45)))
    np.testing.assert_array_equal(a.contrast, b.contrast)
    np.testing.assert_array_equal(np.nan_to_num(a.frequency), np.nan_to_num(b.frequency))
