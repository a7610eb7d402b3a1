"""The candidates of a selection, N_Γ(x, r) (eq. 24), and the entropy gradient at them (eqs. 25-28)."""
from __future__ import annotations

from functools import cached_property
from typing import NamedTuple

import numpy as np

from entromap.explore.frozen import Frozen
from entromap.explore.gradient import entropy_gradient, gaze_direction, normalised_magnitude, plane_gradient
from entromap.explore.plane import neighbourhood, project_on_plane
from entromap.explore.profile import timed
from entromap.explore.region import Region
from entromap.pose import Pose


class Candidates(NamedTuple):
    """The voxels of N_Γ(x, r) (eq. 24)."""

    index: np.ndarray      # (N, 3) global voxel indices l
    local: np.ndarray      # (N, 3) indices into the context's dense arrays
    centres: np.ndarray    # (N, 3) w(l), m
    distance: np.ndarray   # (N,) ‖u(x, l)‖, m (eq. 23)


class Gradient(NamedTuple):
    """The entropy gradient at the candidates (eqs. 25-28)."""

    plane: np.ndarray      # (N, 3) ∇H_Γ(l), bits/m
    magnitude: np.ndarray  # (N,) ‖∇H_Γ(l)‖_N in [0, 1]
    gaze: np.ndarray       # (N, 3) p̂(l), zero rows where ∇H_Γ(l) = 0


class Neighbourhood(Frozen):
    """The voxels of Γ (spanned by ``p``, ``q`` through the sensor at ``pose``) within ``search_radius``
    (m) of the sensor, inside ``region`` (and the index box ``box``, ``(lo, hi)``, when one is given), and
    the entropy gradient at them."""

    def __init__(self, region: Region, pose: Pose, search_radius: float, p, q, box=None):
        self._set(region=region, pose=pose, search_radius=search_radius, p=p, q=q, box=box, profiler=region.profiler)

    @cached_property
    @timed
    def candidates(self) -> Candidates:
        """N_Γ(x, r), eq. (24) (within :attr:`search_radius` instead of r when that is given)."""
        g = self.region
        lo, hi = (g.lo, g.hi) if self.box is None else (np.maximum(g.lo, self.box[0]), np.minimum(g.hi, self.box[1]))
        if g.empty or np.any(hi <= lo):
            idx = np.empty((0, 3), dtype=np.int64)
        else:
            idx = neighbourhood(g.grid, self.pose.position, self.search_radius, self.p, self.q, lo, hi)
        centres = g.grid.centre(idx)
        return Candidates(idx, idx - g.lo, centres, np.linalg.norm(centres - self.pose.position, axis=1))

    @cached_property
    @timed
    def gradient(self) -> Gradient:
        """∇H_Γ(l), ‖∇H_Γ(l)‖_N and p̂(l) at the candidates, eqs. (25)-(28)."""
        eps = self.region.voxel_size
        g = plane_gradient(entropy_gradient(self.region.entropy, self.candidates.local, eps), self.p, self.q)
        return Gradient(g, normalised_magnitude(g, eps, self.region.map.bins), gaze_direction(g))

    @cached_property
    def gaze(self) -> np.ndarray:
        """Gaze of each candidate: p̂(l) (eq. 28) where ∇H_Γ(l) ≠ 0.

        Elsewhere (for strategies other than the paper's, which never pick such
        a voxel) the direction in Γ from the robot to the candidate, or the
        current heading in Γ for the robot's own voxel.
        """
        gaze = self.gradient.gaze.copy()
        undefined = ~gaze.any(axis=1)
        if undefined.any():
            away = project_on_plane(self.candidates.centres[undefined] - self.pose.position, self.p, self.q)
            away[~away.any(axis=1)] = self.p
            gaze[undefined] = gaze_direction(away)
        return gaze
