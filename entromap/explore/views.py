"""The candidates' visible regions Z_i(Y_l) (eqs. 12, 15) over a selection's region: one table of
cone offsets for the gaze axes asked for so far, and sums of dense weights over each view."""
from __future__ import annotations

import numpy as np

from entromap.explore.cones import GazeRing, cone_mask, cone_sums, cone_table
from entromap.explore.frozen import Frozen
from entromap.explore.profile import timed
from entromap.explore.region import Region
from entromap.geometry import pack_keys


def camera_fields(body, params) -> tuple[float, float] | None:
    """The (horizontal, vertical) half fields, rad, of ``body``'s camera when ``params`` (ExploreParams)
    make views its frustum (``visible_region``); None for eq. (12)'s cone."""
    if params.visible_region != "frustum":
        return None
    return body.horizontal_half_fov_rad, body.vertical_half_fov_rad


def gaze_ring(pose, plane: str, p, q, n: int) -> GazeRing:
    """The candidates' ``n`` gaze axes: the sensor turned in Γ, level (at the sensor's pitch) or
    spanned by the plane's axes ``p``, ``q``."""
    if plane == "level":
        phi = pose.pitch
        return GazeRing(np.array([0.0, 0.0, -np.sin(phi)]), np.array([np.cos(phi), 0.0, 0.0]),
                        np.array([0.0, np.cos(phi), 0.0]), n)
    return GazeRing(np.zeros(3), p, q, n)


class Views(Frozen):
    """Visible regions of range ``r`` (m) and half-angle ``alpha`` (rad) at the candidates' voxels
    ``local`` (N, 3, indices into ``region``), on the axes of ``ring``; occlusion-aware views end at
    the region's :attr:`~Region.blocked` voxels; with the camera's half ``fields`` (rad) they are its
    frustum inside the cone (:func:`~entromap.explore.cones.cone_table`)."""

    def __init__(self, region: Region, ring: GazeRing, local, r: float, alpha: float, occlusion_aware: bool,
                 fields=None):
        self._set(region=region, ring=ring, local=local, r=r, alpha=alpha, occlusion_aware=bool(occlusion_aware),
                  fields=fields, profiler=region.profiler, _table=None, _table_axes=np.zeros(ring.n, dtype=bool))

    @timed
    def cone_table(self, axes):
        """Visible-region offsets (eq. 12 in voxels) for at least the ring's ``axes``: built once for the
        axes asked for, and rebuilt (for the union) only when a later call needs more."""
        axes = np.unique(axes)
        if self._table is None or not self._table_axes[axes].all():
            self._table_axes[axes] = True
            lz = self.local[:, 2]
            dz = (-int(lz.max()), self.region.shape[2] - 1 - int(lz.min())) if len(lz) else None
            self._set(_table=cone_table(self.ring, self.r / self.region.voxel_size, self.alpha,
                                        with_ancestors=self.occlusion_aware, dz_range=dz,
                                        axes=np.flatnonzero(self._table_axes), fields=self.fields))
        return self._table

    @timed
    def cone_sums(self, weights, which, axes, bits, blocked=None):
        """Sums of dense ``weights`` (K, *shape) over the views of candidates ``which`` on ``axes``, and the
        OR of ``bits`` over each (see :func:`~entromap.explore.cones.cone_sums`); what hides voxels from
        a view is the region's :attr:`~Region.blocked` unless ``blocked`` is given."""
        blocked = self.region.blocked if blocked is None else blocked
        return cone_sums(self.cone_table(axes), self.local[which], axes, weights, bits, blocked)

    def keys(self, i: int, axis: int, where: np.ndarray) -> np.ndarray:
        """Packed keys of the voxels of candidate ``i``'s view on ``axis`` where the dense mask ``where`` holds."""
        view = cone_mask(self.cone_table(np.array([axis])), self.local[i], axis, self.region.shape, self.region.blocked)
        return pack_keys(np.argwhere(view & where) + self.region.lo)
