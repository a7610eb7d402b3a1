"""The probabilistic volumetric map: a sparse set of voxels holding coverage pdfs (paper §III)."""
from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache

import numba
import numpy as np
from numpy.typing import ArrayLike

from entromap.cores import deal
from entromap.entropy import map_entropy
from entromap.geometry import (KEY_BITS, VoxelGrid, as_point, as_points, box_rows, pack_keys, unpack_key, unpack_keys,
                               x_slab)
from entromap.raytrace import key_of, ray_args, scan_voxels, traced_ray, voxel_of
from entromap.recent_scans import RECENT, rays_digest
from entromap.sensor_model import COUNT_DTYPE, SensorModel
from entromap.validate import integer, number, positive


@dataclass(frozen=True)
class Scan:
    """One batch's voxels (sorted keys) and its observations of each, ``(n_hit, n_free)`` uint8 per voxel
    (a scan adds at most the sensor model's rays per scan) under its evidence mode, for a grid layout."""

    keys: np.ndarray
    counts: np.ndarray
    layout: tuple


MAX_BINS = 1024
"""Most coverage bins a map may have: entropy tables grow with bins x count_cap**2."""

DENSE_LOOKUP_LIMIT = 1 << 22
"""Bounded maps up to this many voxels look counts up in a dense copy (4 bytes a voxel) when tracing."""

KEY_LIMIT = (1 << (3 * KEY_BITS)) - 1
"""Largest packed voxel key (:func:`entromap.geometry.pack_keys`)."""


class VoxelMap:
    """Voxels of edge ε whose coverage C_l is known through p(c_l | M_k), quantised in b bins.

    Observed voxels are stored sparsely as sorted 64-bit keys with per-class
    counts ``(n_hit, n_free)``, the sufficient statistics of the sensor model
    (see :mod:`entromap.sensor_model`): 12 bytes per voxel. Unobserved voxels
    hold the uniform prior (H = log2 b bits, E[C] = 0.5) without being stored.

    Parameters
    ----------
    voxel_size : float
        Voxel edge ε in metres.
    bins : int
        Number b of coverage bins of each pdf.
    bounds : ((x0, y0, z0), (x1, y1, z1)) or None
        The mapped volume in metres; rays are clipped to it and only voxels inside are kept.
    model : SensorModel, optional
        Measurement model parameters.
    """

    def __init__(self, voxel_size: float = 0.1, bins: int = 128, bounds: ArrayLike | None = None,
                 model: SensorModel | None = None):
        integer("bins", bins, 2, MAX_BINS)
        self.grid = VoxelGrid(voxel_size, bounds)
        self.bins = int(bins)
        self.model = model or SensorModel()
        self._keys = np.empty(0, dtype=np.int64)
        self._counts = np.empty((0, 2), dtype=COUNT_DTYPE)    # columns: n_hit, n_free
        self._entropy = None                                 # H(C | M_k) of the store as it is, once read

    # -- geometry -----------------------------------------------------------------
    @property
    def voxel_size(self) -> float:
        return self.grid.voxel_size

    @property
    def bounds(self) -> np.ndarray | None:
        return None if self.grid.bounds is None else self.grid.bounds.copy()

    def __len__(self) -> int:
        return len(self._keys)

    @property
    def nbytes(self) -> int:
        """Bytes held by the map's voxel storage."""
        return self._keys.nbytes + self._counts.nbytes

    # -- measurement update ----------------------------------------------------------
    def integrate(self, points: ArrayLike, origin: ArrayLike, max_range: float | None = None,
                  cut: ArrayLike | None = None) -> None:
        """Bayesian update with one batch M_k = (x_k, V_k) of rays from ``origin`` to ``points``.

        Hit evidence where a ray ends, free evidence where rays cross: one count per
        ray (at most ``model.max_rays_per_voxel`` of each class per voxel) with
        ``evidence="per-ray"``, one per voxel, hit winning, with ``"per-scan"``. Rays longer
        than ``max_range`` metres (None: no limit) are truncated there. Rays flagged in
        ``cut`` (N bools) ended at something not to be mapped, a teammate's body: they
        give their free evidence and no hit.
        """
        self.integrate_scan(self.scan(points, origin, max_range, cut))

    def scan(self, points: ArrayLike, origin: ArrayLike, max_range: float | None = None,
             cut: ArrayLike | None = None) -> "Scan":
        """The voxels one batch touches and their class, without updating: integrate it with
        :meth:`integrate_scan`, into this map or any map of the same grid and sensor model."""
        return self._traced(*self._scan_rays(points, origin, max_range, cut))

    def shared_scan(self, points: ArrayLike, origin: ArrayLike, max_range: float | None = None,
                    cut: ArrayLike | None = None) -> "Scan":
        """:meth:`scan` of a batch a teammate shared: every receiver that cuts it alike traces it into
        the same voxels, so the process keeps it (:mod:`entromap.recent_scans`) and traces it once."""
        pts, org, mr, cut = self._scan_rays(points, origin, max_range, cut)
        return RECENT.get((self._layout(), rays_digest(org, pts, mr, cut)), lambda: self._traced(pts, org, mr, cut))

    def _scan_rays(self, points, origin, max_range, cut):
        """:meth:`_rays` and the validated ``cut`` flags."""
        pts, org, mr = self._rays(points, origin, max_range)
        if cut is not None:
            cut = np.asarray(cut)
            if cut.shape != (len(pts),) or cut.dtype != np.bool_:
                raise ValueError(f"cut must be {len(pts)} bools, one per point, got {cut.dtype} of shape {cut.shape}")
        return pts, org, mr, cut

    def _traced(self, pts, org, mr, cut) -> "Scan":
        keys, counts = scan_voxels(self.grid, org, pts, mr, self.model.free_margin_m, self.model.rays_per_scan,
                                   self.model.evidence == "per-scan", cut)
        return Scan(keys, counts, self._layout())

    def integrate_scan(self, scan: "Scan") -> None:
        """Bayesian update with a scan made by :meth:`scan`: its counts add to the voxels'."""
        self.integrate_scans([scan])

    def integrate_scans(self, scans: Sequence["Scan"]) -> None:
        """Bayesian updates with scans made by :meth:`scan`, one after another, in one pass over the
        store: the map :meth:`integrate_scan` would leave, scan by scan (clamps included), at the cost
        of one merge rather than one per scan (a robot hears a batch from every teammate a cycle)."""
        for scan in scans:
            if scan.layout != self._layout():
                raise ValueError("the scan was made for another grid or sensor model")
        if not scans:
            return
        keys, counts = scans[0].keys, scans[0].counts
        if len(scans) > 1:
            keys = np.concatenate([scan.keys for scan in scans])
            order = np.argsort(keys, kind="stable")                 # a key the scans share: in their order
            keys, counts = keys[order], np.concatenate([scan.counts for scan in scans])[order]
        self._keys, self._counts = _merge(self._keys, self._counts, keys, counts, self.model.count_cap)
        self._entropy = None

    def _rays(self, points, origin, max_range):
        """Validated rays: end points, origin (each within the keys' reach) and max range."""
        pts = as_points(points)
        org = as_point(origin, "origin")
        self.grid.check_keyable(pts)
        self.grid.check_keyable(org, "origin")
        return pts, org, None if max_range is None else positive("max_range", max_range)

    def _layout(self):
        return (self.voxel_size, None if self.grid.bounds is None else self.grid.bounds.tobytes(), self.model)

    def ray_information(self, points: ArrayLike, origin: ArrayLike, max_range: float | None = None) -> np.ndarray:
        """Bits each ray alone would remove from the map's entropy if integrated now, (N,)."""
        pts, org, mr = self._rays(points, origin, max_range)
        entropy, _ = self.model.tables(self.bins)
        out = np.zeros(len(pts))
        deal(_ray_information, org, pts, ray_args(self.grid, mr, self.model.free_margin_m), self._keys,
             self._counts, self._dense_counts(), entropy, self.model.count_cap, out)
        return out

    def _dense_counts(self) -> np.ndarray:
        """Counts over the whole bounds in C order, for direct look-up; empty when too large or unbounded."""
        if self.grid.bounds is None or self.grid.n_voxels > DENSE_LOOKUP_LIMIT:
            return np.zeros((0, 2), dtype=COUNT_DTYPE)
        dense = np.zeros((*self.grid.shape, 2), dtype=COUNT_DTYPE)
        for c in range(2):
            _scatter_box(self._keys, self.grid.lo_index, self._counts[:, c], dense[..., c])
        return dense.reshape(self.grid.n_voxels, 2)

    # -- queries ------------------------------------------------------------------
    def _lookup_counts(self, keys):
        if len(self._keys) == 0:
            zero = np.zeros(len(keys), dtype=np.int64)
            return zero, zero.copy()
        pos, found = self._find(keys)
        h = np.where(found, self._counts[pos, 0], 0).astype(np.int64)
        f = np.where(found, self._counts[pos, 1], 0).astype(np.int64)
        return h, f

    def _find(self, keys):
        """Where packed ``keys`` are (or would go) in the non-empty sorted store, and which are stored."""
        pos = np.minimum(np.searchsorted(self._keys, keys), len(self._keys) - 1)
        return pos, self._keys[pos] == keys

    def holds(self, keys) -> np.ndarray:
        """Which of the packed voxel ``keys`` (int64) are stored, i.e. observed."""
        keys = np.asarray(keys, dtype=np.int64)
        return np.zeros(len(keys), dtype=bool) if len(self._keys) == 0 else self._find(keys)[1]

    def _voxel_stat(self, points, which: int):
        pts = as_points(points)
        h, f = self._lookup_counts(pack_keys(self.grid.index(pts)))
        return self.model.tables(self.bins)[which][h, f]

    def voxel_entropy(self, points: ArrayLike) -> np.ndarray:
        """H(C_l | M_k), eq. (10), in bits, of the voxels holding the points, (N,)."""
        return self._voxel_stat(points, 0)

    def expected_coverage(self, points: ArrayLike) -> np.ndarray:
        """E[C_l | M_k] of the voxels holding the points, (N,); 0.5 for unobserved ones."""
        return self._voxel_stat(points, 1)

    def histogram(self, points: ArrayLike) -> np.ndarray:
        """The explicit coverage pdfs p(c_l | M_k), (N, b), of the voxels holding the points."""
        h, f = self._lookup_counts(pack_keys(self.grid.index(as_points(points))))
        return self.model.histogram(h, f, self.bins)

    def observed_entropies(self) -> np.ndarray:
        """Entropy in bits of each stored voxel, in key order."""
        return _looked_up(self.model.tables(self.bins)[0], self._counts)

    def observed_coverage(self) -> np.ndarray:
        """E[C] of each stored voxel, in key order."""
        return _looked_up(self.model.tables(self.bins)[1], self._counts)

    def observed_keys(self) -> np.ndarray:
        """Packed keys (K,) of the stored voxels, sorted (read-only view)."""
        keys = self._keys.view()
        keys.flags.writeable = False
        return keys

    def observed_counts(self) -> np.ndarray:
        """Counts (K, 2) ``(n_hit, n_free)`` of each stored voxel, in key order (read-only view)."""
        counts = self._counts.view()
        counts.flags.writeable = False
        return counts

    def observed_indices(self) -> np.ndarray:
        """Integer indices (K, 3) of the stored voxels, in key order. Not kept: 24 bytes a voxel, where
        the map holds 12; the kernels that pass over the stored voxels read their keys."""
        return unpack_keys(self._keys)

    def observed_box(self) -> tuple[np.ndarray, np.ndarray] | None:
        """The index box ``(lo, hi)`` (``hi`` exclusive) of the stored voxels, or None when there are none."""
        if len(self._keys) == 0:
            return None
        _, y, z = unpack_key(self._keys)
        x0, x1 = unpack_key(self._keys[[0, -1]])[0]          # keys are x-major
        return (np.array([x0, y.min(), z.min()], dtype=np.int64),
                np.array([x1 + 1, y.max() + 1, z.max() + 1], dtype=np.int64))

    def count_within(self, mask: np.ndarray, lo: ArrayLike) -> int:
        """How many stored voxels the bool ``mask`` (a box from voxel index ``lo``) holds."""
        lo = np.asarray(lo, dtype=np.int64)
        part = x_slab(self._keys, lo[0], lo[0] + mask.shape[0])
        return int(_count_box(self._keys[part], lo, np.ascontiguousarray(mask, dtype=np.bool_)))

    def entropy(self) -> float:
        """H(C | M_k), eq. (11), in bits: every voxel of the bounds, or the observed ones when unbounded."""
        # Kept until the next update: a mission reads every robot's map after each robot's cycle.
        if self._entropy is None:
            n_prior = self.grid.n_voxels - len(self) if self.grid.bounds is not None else 0
            self._entropy = map_entropy(self.observed_entropies(), n_prior, self.bins)
        return self._entropy

    def occupied(self, threshold: float | None = None) -> np.ndarray:
        """Which stored voxels are occupied, in key order: believed covered by the sensor model's
        rule (:meth:`observed_covered`), or, given a ``threshold``, those whose E[C] exceeds it."""
        if threshold is None:
            return self.observed_covered()
        number("threshold", threshold, 0.0, 1.0)
        return self.observed_coverage() > threshold

    def occupied_centres(self, threshold: float | None = None) -> np.ndarray:
        """Centres (K, 3) of the stored voxels :meth:`occupied` picks."""
        return self.grid.centre(self.observed_indices()[self.occupied(threshold)])

    def _dense(self, lo, hi, table, fill, dtype):
        """``table[n_hit, n_free]`` (a table of every count pair) over the index box [lo, hi), ``fill`` at
        unobserved voxels: read for the stored voxels of the box's (x, y) columns alone (:func:`box_rows`),
        not for the whole store (a selection's box is a small part of a large team's map)."""
        lo = np.asarray(lo, dtype=np.int64)
        hi = np.asarray(hi, dtype=np.int64)
        if lo.shape != (3,) or hi.shape != (3,) or np.any(hi <= lo):
            raise ValueError(f"dense region needs lo < hi index 3-vectors, got {lo} and {hi}")
        out = np.full(tuple(hi - lo), fill, dtype=dtype)
        _scatter_rows(self._keys, self._counts, *box_rows(self._keys, lo, hi), lo, table, out)
        return out

    def dense_entropy(self, lo: ArrayLike, hi: ArrayLike) -> np.ndarray:
        """Voxel entropies (bits) over the index box [lo, hi), unobserved voxels at log2 b."""
        return self._dense(lo, hi, self.model.tables(self.bins)[0], np.log2(self.bins), np.float64)

    def dense_expected_coverage(self, lo: ArrayLike, hi: ArrayLike) -> np.ndarray:
        """E[C] over the index box [lo, hi), unobserved voxels at 0.5."""
        return self._dense(lo, hi, self.model.tables(self.bins)[1], 0.5, np.float64)

    def dense_scan_information(self, lo: ArrayLike, hi: ArrayLike) -> np.ndarray:
        """Expected entropy drop (bits) of one more scan over the index box [lo, hi)
        (:meth:`SensorModel.scan_information`; unobserved voxels at that of no counts)."""
        table = self.model.scan_information(self.bins)
        return self._dense(lo, hi, table, table[0, 0], np.float64)

    def observed_covered(self) -> np.ndarray:
        """Whether each stored voxel is believed covered, in key order: a ray returned from it
        (n_hit > 0) and its E[C] is above the sensor model's ``obstacle_coverage``. (Without a
        return, a high E[C] is only the prior's spread over a few free observations.) What
        obstructs a body, hides what lies behind it, and is not known free."""
        return self.model.covered(self._counts[:, 0], self.observed_coverage())

    def dense_covered(self, lo: ArrayLike, hi: ArrayLike) -> np.ndarray:
        """Which voxels of the index box [lo, hi) are believed covered (:meth:`observed_covered`)."""
        return self._dense(lo, hi, self.model.covered_table(self.bins), False, bool)

    def dense_observed(self, lo: ArrayLike, hi: ArrayLike) -> np.ndarray:
        """Which voxels of the index box [lo, hi) have been observed."""
        return self._dense(lo, hi, _everywhere(self.model.count_cap + 1), False, bool)

    # -- persistence -----------------------------------------------------------------
    def arrays(self) -> dict[str, np.ndarray]:
        """The voxel store, as read-only views: what :meth:`from_arrays` takes back.

        Returns
        -------
        dict
            ``"keys"``: (K,) int64, the observed voxels' keys (:func:`entromap.geometry.pack_keys`
            of their indices), sorted and unique. ``"counts"``: (K, 2) uint16, each voxel's
            observations ``(n_hit, n_free)``, at most ``model.count_cap``.
        """
        keys = self._keys.view()
        keys.flags.writeable = False
        return {"keys": keys, "counts": self.observed_counts()}

    @classmethod
    def from_arrays(cls, keys: ArrayLike, counts: ArrayLike, voxel_size: float = 0.1, bins: int = 128,
                    bounds: ArrayLike | None = None, model: SensorModel | None = None) -> "VoxelMap":
        """A map of the given grid and model holding a copy of a voxel store laid out as :meth:`arrays`'.

        ``keys`` and ``counts`` may be of any integer dtype. Raises ValueError when they are not
        such a store: shapes that do not match, keys not sorted and unique or outside the bounds,
        counts negative or above ``model.count_cap``.
        """
        m = cls(voxel_size, bins, bounds, model)
        keys, counts = np.asarray(keys), np.asarray(counts)
        if keys.ndim != 1 or not np.issubdtype(keys.dtype, np.integer):
            raise ValueError(f"voxel keys must be a 1-D integer array, got {keys.dtype} of shape {keys.shape}")
        if counts.shape != (len(keys), 2) or not np.issubdtype(counts.dtype, np.integer):
            raise ValueError(f"{len(keys)} voxel keys but {counts.dtype} counts of shape {counts.shape}, "
                             f"expected ({len(keys)}, 2)")
        if len(keys) and (keys[0] < 0 or np.any(keys[1:] <= keys[:-1])):
            raise ValueError("voxel keys are not unique, sorted and non-negative")
        if len(keys) and keys[-1] > KEY_LIMIT:      # e.g. uint64 keys, which int64 would wrap
            raise ValueError(f"voxel keys exceed the packing range (largest {keys[-1]}, at most {KEY_LIMIT})")
        keys = keys.astype(np.int64)
        if not m.grid.inside(unpack_keys(keys)).all():
            raise ValueError("voxel keys lie outside the map's bounds")
        if len(counts) and (counts.min() < 0 or counts.max() > m.model.count_cap):
            raise ValueError(f"counts are negative or exceed the sensor model's count_cap {m.model.count_cap}")
        m._keys, m._counts = keys, counts.astype(COUNT_DTYPE)
        return m

    def save(self, path: str | os.PathLike) -> None:
        """Write the map to one versioned ``.npz`` file, atomically."""
        from entromap.io.native import save_map
        save_map(self, path)

    @classmethod
    def load(cls, path: str | os.PathLike) -> "VoxelMap":
        """Read a map written by :meth:`save`."""
        from entromap.io.native import load_map
        return load_map(path)

    @classmethod
    def from_octomap(cls, path: str | os.PathLike, bins: int = 128, model: SensorModel | None = None,
                     bounds: ArrayLike | None = None) -> "VoxelMap":
        """Read an OctoMap ``.bt`` / ``.ot`` file (needs ``entromap[octomap]``); the pdfs are made from
        the stored probabilities as :mod:`entromap.io.octomap` states."""
        from entromap.io.octomap import read_octomap
        return read_octomap(path, bins, model, bounds)

    def copy(self) -> "VoxelMap":
        other = VoxelMap(self.voxel_size, self.bins, self.bounds, self.model)
        other._keys, other._counts = self._keys.copy(), self._counts.copy()
        return other

    def __repr__(self):
        return (f"VoxelMap(voxel_size={self.voxel_size}, bins={self.bins}, "
                f"bounds={None if self.grid.bounds is None else self.grid.bounds.tolist()}, observed={len(self)})")


@numba.njit(cache=True, nogil=True)
def _scatter_box(keys, lo, values, out):
    """out[l − lo] = values[n] for every voxel l of keys[n] inside the box ``out`` covers from lo."""
    nx, ny, nz = out.shape
    for n in range(keys.shape[0]):
        x, y, z = voxel_of(keys[n])
        i, j, k = x - lo[0], y - lo[1], z - lo[2]
        if 0 <= i < nx and 0 <= j < ny and 0 <= k < nz:
            out[i, j, k] = values[n]


@lru_cache(maxsize=4)
def _everywhere(n: int) -> np.ndarray:
    """An (n, n) table of True: every count pair is of an observed voxel."""
    table = np.ones((n, n), dtype=bool)
    table.setflags(write=False)
    return table


def _looked_up(table: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """table[counts[:, 0], counts[:, 1]], by a flat index: a third of the time of the fancy index by two
    columns of small integers, which a mission pays for every map after every cycle (its entropy). Not a
    kernel: a first kernel call costs numba's typing, half a second of an export."""
    return np.take(table.ravel(), counts[:, 0].astype(np.intp) * table.shape[1] + counts[:, 1])


@numba.njit(cache=True, nogil=True)
def _scatter_rows(keys, counts, starts, stops, lo, table, out):
    """out[l − lo] = table[counts[n]] for every voxel l of keys[n], n in the rows starts[r]:stops[r]
    (:func:`box_rows`: voxels of the box's (x, y) columns), whose z lies in the box ``out`` covers."""
    nz = out.shape[2]
    for r in range(starts.shape[0]):
        for n in range(starts[r], stops[r]):
            x, y, z = voxel_of(keys[n])
            if 0 <= z - lo[2] < nz:
                out[x - lo[0], y - lo[1], z - lo[2]] = table[counts[n, 0], counts[n, 1]]


@numba.njit(cache=True, nogil=True)
def _count_box(keys, lo, mask):
    """How many voxels of ``keys`` lie where ``mask`` (a box from lo) holds."""
    nx, ny, nz = mask.shape
    total = 0
    for n in range(keys.shape[0]):
        x, y, z = voxel_of(keys[n])
        i, j, k = x - lo[0], y - lo[1], z - lo[2]
        if 0 <= i < nx and 0 <= j < ny and 0 <= k < nz and mask[i, j, k]:
            total += 1
    return total


@numba.njit(cache=True, nogil=True)
def _merge(keys, counts, skeys, scounts, cap):
    """Merge scans' sorted keys and count pairs into the sorted store, adding the counts; a key the
    scans hold more than once takes its counts in their order, clamped after each (as scan by scan)."""
    n, m = len(keys), len(skeys)
    out_k = np.empty(n + m, dtype=np.int64)
    out_c = np.empty((n + m, 2), dtype=COUNT_DTYPE)
    i = j = o = 0
    while i < n or j < m:
        if j >= m or (i < n and keys[i] < skeys[j]):
            out_k[o] = keys[i]
            out_c[o, 0] = counts[i, 0]
            out_c[o, 1] = counts[i, 1]
            i += 1
        else:
            h = 0
            f = 0
            key = skeys[j]
            if i < n and keys[i] == key:
                h = np.int64(counts[i, 0])
                f = np.int64(counts[i, 1])
                i += 1
            while j < m and skeys[j] == key:
                h += np.int64(scounts[j, 0])
                f += np.int64(scounts[j, 1])
                while h > cap or f > cap:   # clamp: halve both, keeping their ratio
                    h = (h + 1) // 2
                    f = (f + 1) // 2
                j += 1
            out_k[o] = key
            out_c[o, 0] = h
            out_c[o, 1] = f
        o += 1
    return out_k[:o].copy(), out_c[:o].copy()


@numba.njit(cache=True, nogil=True)
def _ray_information(origin, ends, a, keys, counts, dense, entropy, cap, out, first, step):
    """Per ray of first, first + step, ... (:func:`entromap.cores.deal`), into ``out``: the entropy its
    integration alone would remove (one count per voxel it meets)."""
    buf = np.empty((256, 3), dtype=np.int64)
    use_dense = dense.shape[0] > 0
    lo_idx = a.lo_idx
    ny, nz = a.hi_idx[1] - lo_idx[1], a.hi_idx[2] - lo_idx[2]
    for r in range(first, ends.shape[0], step):
        buf, n_free, hit, e = traced_ray(origin, ends[r], a, buf)
        if hit:   # the buffer always has room past the free voxels (ray_segment sizes it with a margin)
            buf[n_free, 0], buf[n_free, 1], buf[n_free, 2] = e[0], e[1], e[2]
        drop = 0.0
        for j in range(n_free + hit):
            x, y, z = buf[j, 0], buf[j, 1], buf[j, 2]
            if use_dense:     # inline look-ups: a helper function here costs ten times the traversal
                i = ((x - lo_idx[0]) * ny + y - lo_idx[1]) * nz + z - lo_idx[2]
                h, f = np.int64(dense[i, 0]), np.int64(dense[i, 1])
            else:
                key = key_of(x, y, z)
                i = np.searchsorted(keys, key)
                h = f = np.int64(0)
                if i < len(keys) and keys[i] == key:
                    h, f = np.int64(counts[i, 0]), np.int64(counts[i, 1])
            if j < n_free:
                drop += entropy[h, f] - entropy[h, min(f + 1, cap)]
            else:
                drop += entropy[h, f] - entropy[min(h + 1, cap), f]
        out[r] = drop
