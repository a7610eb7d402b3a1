"""What produced a result: the versions of the packages a mission's numbers depend on.

The same seed gives the same mission only with the same versions (a newer numpy or Open3D moves
floating-point sums, and a mission branches on them), so every ``summary.json`` and results row
records them beside its figures.
"""
from functools import lru_cache
from importlib import metadata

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
