"""entromap: probabilistic volumetric maps and entropy-gradient exploration for robot teams.

Rocha, Dias & Carvalho, "Entropy Gradient-based Exploration with Cooperative
Robots in 3-D Mapping Missions". This package is the robot software: it never
imports pybullet or labsim, so a real rig can drive it.
"""
from entromap.determinism import warn_if_numpy_came_first

warn_if_numpy_came_first()    # before anything imports NumPy

from importlib.metadata import PackageNotFoundError, version

from entromap.lazy import lazy_names

__all__ = ["VoxelMap", "Pose"]
__getattr__, __dir__ = lazy_names(__name__, {"VoxelMap": "entromap.map", "Pose": "entromap.pose"})
try:
    __version__ = version("entromap")   # declared once, in pyproject.toml
except PackageNotFoundError:          # a source tree that was never installed
    __version__ = "unknown"
