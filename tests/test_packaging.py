"""The package as a user installs it: every package listed, the assets inside, the command line runs."""
from __future__ import annotations

import json
import os
import site
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import pytest
from setuptools import find_packages

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
SETUPTOOLS = PYPROJECT["tool"]["setuptools"]


def test_every_package_of_the_tree_is_listed():
    """pyproject lists packages by hand (two are mapped from other folders): a new subpackage must be added."""
    package_dir = SETUPTOOLS["package-dir"]
    tree = {*find_packages(ROOT, include=["entromap", "entromap.*", "labsim", "labsim.*"]),
            *(name for name, folder in package_dir.items() if (ROOT / folder).is_dir())}
    assert set(SETUPTOOLS["packages"]) == tree


def test_console_script_points_at_the_mapped_cli():
    module, func = PYPROJECT["project"]["scripts"]["entromap"].split(":")
    package, _, name = module.partition(".")
    assert SETUPTOOLS["package-dir"][package] == "cli"
    assert hasattr(__import__(f"cli.{name}", fromlist=[func]), func)


def test_shipped_assets_match_the_package_data_globs():
    """Every file of assets/ is one the wheel takes (the globs are by suffix)."""
    suffixes = {Path(g).suffix for g in SETUPTOOLS["package-data"]["labsim._assets"]}
    files = [p for p in (ROOT / "assets").rglob("*") if p.is_file()]
    assert files and {p.suffix for p in files} <= suffixes


@pytest.mark.slow
def test_wheel_installed_outside_the_checkout_runs_a_mission(tmp_path):
    wheels = tmp_path / "wheels"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(wheels), str(ROOT)],
                   check=True, capture_output=True)
    (wheel,) = wheels.glob("entromap-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    assert "labsim/_assets/worlds/box.toml" in names and "entromap_cli/main.py" in names
    assert not any(n.startswith(("cli/", "assets/", "tests/")) for n in names)

    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    python = venv / "bin" / "python"
    purelib = subprocess.run([python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                             check=True, capture_output=True, text=True).stdout.strip()
    # the test environment's dependencies, after the venv's own packages (a plain path: its .pth files,
    # the editable install's among them, are not run, so entromap comes from the wheel)
    (Path(purelib) / "_test_env.pth").write_text("\n".join(site.getsitepackages()) + "\n")
    subprocess.run([sys.executable, "-m", "pip", "--python", str(python), "install", "-q", "--no-deps",
                    "--no-index", str(wheel)], check=True, capture_output=True)

    work = tmp_path / "elsewhere"
    work.mkdir()
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    where = subprocess.run([python, "-c", "import labsim.assets as a; print(a.ASSETS_DIR)"], cwd=work, env=env,
                           check=True, capture_output=True, text=True).stdout.strip()
    assert Path(where).is_relative_to(purelib)
    run = subprocess.run([venv / "bin" / "entromap", "mission", "--world", "box", "--sensor", "raycast",
                          "--max-time", "20", "--out", "out", "--quiet"], cwd=work, env=env,
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    out = work / "out"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["world"] == "box" and summary["robots"] == 2
    for name in ("map.npz", "map.ply", "entropy.png", "mission.png", "config.toml"):
        assert (out / name).stat().st_size > 0
