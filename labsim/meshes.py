"""Triangle meshes of boxes and cylinders whose UVs repeat a texture every ``tile`` metres.

They are the visual shapes of a world's box and cylinder objects
(:mod:`labsim.spawn`), so a texture keeps its size in metres on small and
large objects alike.
"""
from __future__ import annotations

import numpy as np


def box_mesh(size: np.ndarray, tile: float):
    """Vertices, triangles, UVs (texture repeats every ``tile`` m) and normals of a box."""
    half = np.asarray(size, float) / 2
    vertices, uvs, normals, indices = [], [], [], []
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], float)
    for axis in range(3):
        u, v = (axis + 1) % 3, (axis + 2) % 3
        for sign in (-1.0, 1.0):
            order = corners if sign > 0 else corners[::-1]       # counter-clockwise seen from outside
            quad = np.zeros((4, 3))
            quad[:, axis] = sign * half[axis]
            quad[:, u] = order[:, 0] * half[u]
            quad[:, v] = order[:, 1] * half[v]
            base = len(vertices)
            vertices.extend(quad)
            uvs.extend(np.stack([quad[:, u] + half[u], quad[:, v] + half[v]], axis=1) / tile)
            normals.extend([np.eye(3)[axis] * sign] * 4)
            indices.extend([[base, base + 1, base + 2], [base, base + 2, base + 3]])
    return np.array(vertices), np.array(indices), np.array(uvs), np.array(normals)


def cylinder_mesh(radius: float, height: float, tile: float, segments: int = 32):
    """Vertices, triangles, UVs and normals of a closed cylinder along z."""
    theta = np.linspace(0.0, 2 * np.pi, segments + 1)           # seam vertex repeated for the UVs
    ring = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    h = height / 2
    side = np.concatenate([np.column_stack([radius * ring, np.full(segments + 1, z)]) for z in (-h, h)])
    side_uv = np.column_stack([np.tile(radius * theta, 2), np.repeat([0.0, height], segments + 1)]) / tile
    side_n = np.column_stack([np.tile(ring, (2, 1)), np.zeros(2 * (segments + 1))])
    k = np.arange(segments)
    top = k + segments + 1
    side_idx = np.concatenate([np.stack([k, k + 1, top + 1], 1), np.stack([k, top + 1, top], 1)])
    parts, uv_parts, n_parts, idx_parts = [side], [side_uv], [side_n], [side_idx]
    offset = len(side)
    for z, sign in ((-h, -1.0), (h, 1.0)):
        cap = np.vstack([[0.0, 0.0, z], np.column_stack([radius * ring[:-1], np.full(segments, z)])])
        centre, rim = offset, offset + 1 + k
        rim_next = offset + 1 + (k + 1) % segments
        tri = np.stack([np.full(segments, centre), rim, rim_next], 1)
        idx_parts.append(tri if sign > 0 else tri[:, ::-1])
        parts.append(cap)
        uv_parts.append((cap[:, :2] + radius) / tile)
        n_parts.append(np.tile([0.0, 0.0, sign], (segments + 1, 1)))
        offset += segments + 1
    return np.vstack(parts), np.vstack(idx_parts), np.vstack(uv_parts), np.vstack(n_parts)
