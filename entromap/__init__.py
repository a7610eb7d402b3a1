"""entromap: probabilistic volumetric maps and entropy-gradient exploration for robot teams.

Rocha, Dias & Carvalho, "Entropy Gradient-based Exploration with Cooperative
Robots in 3-D Mapping Missions". This package is the robot software: it never
imports pybullet or labsim, so a real rig can drive it.
"""
from importlib.metadata import PackageNotFoundError, version

from entromap.map import VoxelMap
from entromap.pose import Pose

__all__ = ["VoxelMap", "Pose"]
try:
    __version__ = version("entromap")   # declared once, in pyproject.toml
except PackageNotFoundError:          # a source tree that was never installed
    __version__ = "unknown"
