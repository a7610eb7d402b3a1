"""Navigation over the robot's own map: where the body fits, geodesic costs, paths.

:class:`Traversability` turns the map into a floor grid for one body;
:class:`PathField` gives the path length from the robot to every cell and the
path to any of them (scipy's Dijkstra). The exploration
strategies evaluate reachability (eq. 30) and cost (eq. 32) along these paths,
and the platform follows them.
"""
from entromap.navigation.paths import Path, PathField, line_of_sight, shorten
from entromap.navigation.traversability import UNKNOWN_CELLS, Obstacle, Traversability

__all__ = ["Traversability", "Obstacle", "PathField", "Path", "shorten", "line_of_sight", "UNKNOWN_CELLS"]
