"""The README's Python example runs as written."""

import re
from pathlib import Path

import jndmesh

README = Path(__file__).resolve().parents[2] / "README.md"


def test_readme_python_example_runs(tmp_path, monkeypatch, capsys):
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert blocks, "the README has no Python example"
    monkeypatch.chdir(tmp_path)
    exec(compile(blocks[0], "README.md", "exec"), {})
    out = capsys.readouterr().out
    assert "<jndmesh.Mesh: 2930 vertices, 5856 faces>" in out
    saved = jndmesh.Mesh.load(tmp_path / "spot.obj")
    assert saved.n_faces == 5856


def test_readme_applications_example_runs(tmp_path, monkeypatch, capsys):
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert len(blocks) >= 2, "the README has no applications example"
    monkeypatch.chdir(tmp_path)
    namespace = {"jndmesh": jndmesh, "mesh": jndmesh.Mesh.load(jndmesh.data.sample_mesh_path())}
    exec(compile(blocks[1], "README.md", "exec"), namespace)
    assert abs(float(capsys.readouterr().out) - 0.5) < 1e-3  # jnd noise at beta: S = beta
    assert namespace["q"].bits is not None and (tmp_path / "spot.drc").is_file()


def test_readme_settings_example_runs():
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    block = next(b for b in blocks if "JndSettings(" in b)
    namespace = {"jndmesh": jndmesh, "mesh": jndmesh.Mesh.load(jndmesh.data.sample_mesh_path())}
    exec(compile(block, "README.md", "exec"), namespace)
    assert namespace["q"].bits is not None
