"""The documentation site builds strictly: a broken link, a page left out of the nav or a docstring
mkdocstrings cannot read fails the build."""
from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

# looked up, not imported: the fast loop collects this module but runs none of it
pytestmark = pytest.mark.skipif(not all(importlib.util.find_spec(m) for m in ("mkdocs", "mkdocstrings_handlers.python")),
                                reason="the docs extra: pip install -e '.[docs]'")


@pytest.mark.slow
def test_site_builds_strictly_without_warnings(tmp_path):
    run = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--config-file",
                          str(ROOT / "mkdocs.yml"), "--site-dir", str(tmp_path / "site")],
                         cwd=ROOT, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert "WARNING" not in run.stderr, run.stderr
    api = (tmp_path / "site" / "api" / "map" / "index.html").read_text()
    assert 'id="entromap.map.VoxelMap"' in api            # the reference is read from the docstrings
    assert ":meth:<code>" not in api and "<code>integrate_scan</code>" in api   # Sphinx roles read as code
    assert (tmp_path / "site" / "results" / "coordination_lab" / "index.html").exists()
