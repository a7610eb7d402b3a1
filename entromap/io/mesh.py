"""Cube meshes of occupied voxels, coloured by expected coverage or entropy."""
from __future__ import annotations

import numpy as np

from entromap.validate import one_of

COLOR_BY = ("coverage", "entropy")
"""What voxel colours show: E[C] (viridis) or H / log2 b (magma)."""

# unit cube corners and its 12 triangles, wound counter-clockwise seen from outside
_CORNERS = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0],
                     [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], dtype=np.float64) - 0.5
_TRIANGLES = np.array([[0, 2, 1], [0, 3, 2], [4, 5, 6], [4, 6, 7], [0, 1, 5], [0, 5, 4],
                       [2, 3, 7], [2, 7, 6], [1, 2, 6], [1, 6, 5], [0, 4, 7], [0, 7, 3]])


def occupied_voxels(m, threshold: float | None, color_by: str):
    """Centres (K, 3) of the occupied voxels (:meth:`VoxelMap.occupied`: the sensor model's rule, or
    E[C] > ``threshold``) and their RGB colours (K, 3) in [0, 1]."""
    keep = m.occupied(threshold)
    return m.grid.centre(m.observed_indices()[keep]), voxel_colors(m, color_by)[keep]


def occupied_rule(m, threshold: float | None) -> str:
    """What :func:`occupied_voxels` keeps, in words, for captions and file headers."""
    return m.model.covered_rule if threshold is None else f"E[C] > {threshold:g}"


def voxel_colors(m, color_by: str) -> np.ndarray:
    """RGB colours (K, 3) in [0, 1] of every stored voxel, in key order: E[C] (viridis) or H / log2 b (magma)."""
    from matplotlib import colormaps        # matplotlib is slow to import: only colouring needs it

    one_of("color_by", color_by, COLOR_BY)
    if color_by == "coverage":
        values, cmap = m.observed_coverage(), "viridis"
    else:
        values, cmap = m.observed_entropies() / np.log2(m.bins), "magma"
    return colormaps[cmap](np.clip(values, 0, 1))[:, :3]


def cube_mesh(centres: np.ndarray, colors: np.ndarray, edge: float):
    """Vertices (8K, 3), triangles (12K, 3) and per-vertex colours of K axis-aligned cubes."""
    k = len(centres)
    vertices = (centres[:, None, :] + edge * _CORNERS[None]).reshape(-1, 3)
    triangles = (_TRIANGLES[None] + 8 * np.arange(k)[:, None, None]).reshape(-1, 3)
    return vertices, triangles, np.repeat(colors, 8, axis=0)
