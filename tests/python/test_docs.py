"""The generated API reference (docs/api.md) matches the docstrings of the installed package."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def test_api_reference_is_current():
    r = subprocess.run([sys.executable, str(REPO / "scripts" / "gen_api_docs.py"), "--check"], capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 0, r.stderr


def test_docs_link_to_each_other():
    readme = (REPO / "README.md").read_text()
    for doc in ("docs/model.md", "docs/applications.md", "docs/api.md", "docs/gallery.md"):
        assert doc in readme, f"README does not link {doc}"
        assert (REPO / doc).is_file()
