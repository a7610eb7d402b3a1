"""What produced a result: the versions of the packages a mission's numbers depend on.

The same seed gives the same mission only with the same versions (a newer numpy or Open3D moves
floating-point sums, and a mission branches on them), so every ``summary.json`` and results row
records them beside its figures.
"""
import subprocess
from functools import lru_cache
from importlib import metadata
from pathlib import Path

PACKAGES = ("entromap", "numpy", "scipy", "numba", "llvmlite", "open3d", "opencv-python-headless",
            "pybullet", "matplotlib")
"""The distributions whose versions can change a mission's figures."""


@lru_cache(maxsize=1)
def package_versions() -> dict[str, str]:
    """``{distribution: version}`` for :data:`PACKAGES` as installed (``"absent"`` if not)."""
    versions = {}
    for name in PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = "absent"
    return versions


def source_commit() -> str | None:
    """The short commit of the checkout this code runs from (None outside a git checkout), for the
    results a benchmark writes."""
    try:
        out = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=Path(__file__).resolve().parents[1],
                             capture_output=True, text=True)
    except OSError:                  # no git on this machine
        return None
    return out.stdout.strip() or None
