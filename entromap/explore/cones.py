"""Visible regions of many viewpoints at once: eqs. (12) and (15) tabulated as voxel offsets.

A viewpoint at a voxel centre w(l) sees voxel l + o exactly when the offset o
(in voxels) satisfies eq. (12) scaled by 1/ε, so the visible region of every
candidate with the same gaze is one list of offsets. Candidate gazes form a
ring of D axes ``a(β) = base + cos β·u + sin β·v`` at β = 2πd/D (a sensor
turning in its motion plane Γ); an offset of unit direction d̂ lies in the
cone of a(β) when ``d̂·base + R cos(β − ψ) ≥ cos α`` with (R, ψ) the polar
form of (d̂·u, d̂·v) — an interval of β, so the table is built in time
proportional to its size. :func:`cone_sums` then sums dense weights over each
candidate's region in one compiled pass. With a camera's half ``fields`` the region
is the pinhole frustum inside the cone (``ExploreParams.visible_region``): an offset
o belongs to axis a when, in the camera's frame (a, the side a × n and the up, n
the ring's normal), |o·side| <= tan(h)·(o·a) and |o·up| <= tan(v)·(o·a).

For occlusion-aware visibility each offset also names its *parent*, the voxel
one step back along the ray to the apex: ``round(o (m − 1) / m)`` with m the
largest |o_i|, so parents lie one Chebyshev ring closer. A voxel is seen when
its parent is seen and does not block — a ray tree that follows each voxel's
line of sight to within about one voxel, at one look-up per voxel instead of
one ray traversal.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache

import numba
import numpy as np

from entromap.cores import deal

_TOL = 1e-9
TABLES = 8
"""Cone tables kept for reuse (:func:`cone_table`)."""
TEAMMATE_TABLES = 32
"""Tables of one axis kept apart (a teammate's view, of the heading it announced): each announcement is
read by every other robot's selections until the next, and a team may have 16."""


@dataclass(frozen=True)
class GazeRing:
    """D gaze axes a(β_d) = base + cos β_d·u + sin β_d·v, β_d = 2πd/D (unit vectors by construction)."""

    base: np.ndarray
    u: np.ndarray
    v: np.ndarray
    n: int

    def axes(self) -> np.ndarray:
        """The (D, 3) unit axes."""
        beta = 2 * np.pi * np.arange(self.n) / self.n
        return self.base + np.outer(np.cos(beta), self.u) + np.outer(np.sin(beta), self.v)

    def nearest(self, directions) -> np.ndarray:
        """Index of the axis nearest each direction (N, 3) by its angle β in the (u, v) plane."""
        d = np.asarray(directions, dtype=np.float64)
        beta = np.arctan2(d @ self.v, d @ self.u)
        return np.rint(beta * self.n / (2 * np.pi)).astype(np.int64) % self.n


def camera_frames(ring: GazeRing) -> np.ndarray:
    """(D, 3, 3) frames of a camera on each axis of ``ring``: its axis, its side (the axis × the ring's
    normal, the z axis for a ring of one axis) and its up (side × axis), unit vectors."""
    axes = ring.axes()
    axes = axes / np.linalg.norm(axes, axis=1, keepdims=True)
    normal = np.cross(ring.u, ring.v)
    normal = normal / np.linalg.norm(normal) if np.linalg.norm(normal) > _TOL else np.array([0.0, 0.0, 1.0])
    side = np.cross(axes, normal)
    size = np.linalg.norm(side, axis=1, keepdims=True)
    # an axis along the normal has no side of its own: any perpendicular serves
    other = np.cross(axes, np.array([1.0, 0.0, 0.0]) if abs(normal[0]) < 0.9 else np.array([0.0, 1.0, 0.0]))
    side = np.where(size > _TOL, side / np.maximum(size, _TOL),
                    other / np.maximum(np.linalg.norm(other, axis=1, keepdims=True), _TOL))
    return np.ascontiguousarray(np.stack([axes, side, np.cross(side, axes)], axis=1))


@dataclass(frozen=True)
class ConeTable:
    """Offset lists of the visible region for each axis of a :class:`GazeRing`.

    Attributes
    ----------
    starts : (D + 1,) int64
        Axis d owns entries ``starts[d]:starts[d + 1]``, ordered outwards from the apex.
    offsets : (M, 3) int64
        Voxel offsets from the apex voxel.
    parent : (M,) int64
        Entry of each offset's parent in the same list, −1 for the apex (and for
        all entries when built without ancestors).
    in_cone : (M,) bool
        False for entries kept only as ancestors of visible ones.
    with_ancestors : bool
    """

    starts: np.ndarray
    offsets: np.ndarray
    parent: np.ndarray
    in_cone: np.ndarray
    with_ancestors: bool

    @property
    def max_length(self) -> int:
        """Length of the longest list."""
        return int(np.diff(self.starts).max()) if len(self.starts) > 1 else 0

    @cached_property
    def ray_tree(self) -> tuple[np.ndarray, np.ndarray]:
        """Each list's entries in depth-first order of the parent tree (``order``, entries) and, at each
        position of that order, the position just past its entry's subtree (``after``): an
        occlusion-aware walk skips what a covered voxel hides (tables are cached, so built once)."""
        return _ray_tree(self.starts, self.parent)


def cone_table(ring: GazeRing, r_voxels: float, alpha: float, with_ancestors: bool = False,
               dz_range: tuple[int, int] | None = None, axes=None, fields=None) -> ConeTable:
    """Tabulate V(w(l), a, r, α) of eq. (12) as voxel offsets for the axes of ``ring``.

    Parameters
    ----------
    ring : GazeRing
    r_voxels : float
        Range r / ε, in voxels.
    alpha : float
        Half-angle, rad.
    with_ancestors : bool
        Also keep every ancestor of a visible offset (needed for occlusion).
    dz_range : (int, int), optional
        Keep only offsets with dz in this closed range (the layers the caller's
        box holds), which shortens the lists; ignored with ancestors.
    axes : int array, optional
        Tabulate only these axes (the others get empty lists); all by default.
    fields : (float, float), optional
        The camera's horizontal and vertical half fields of view, rad: the region is then the
        frustum inside the cone. None: the cone of eq. (12).
    """
    n = int(np.floor(r_voxels + _TOL))
    if dz_range is None or with_ancestors:
        dz_range = (-n, n)
    wanted = np.zeros(ring.n, dtype=np.bool_)
    wanted[np.arange(ring.n) if axes is None else np.asarray(axes, dtype=np.int64)] = True
    key = (*(tuple(float(c) for c in x) for x in (ring.base, ring.u, ring.v)), float(r_voxels), float(alpha),
           bool(with_ancestors), int(dz_range[0]), int(dz_range[1]), tuple(np.flatnonzero(wanted).tolist()), ring.n,
           None if fields is None else tuple(float(f) for f in fields))
    return _tabulated(*key) if ring.n > 1 else _teammate_tabulated(*key)


@lru_cache(maxsize=TABLES)
def _tabulated(base, u, v, r_voxels, alpha, with_ancestors, dz_lo, dz_hi, axes, n_axes, fields) -> ConeTable:
    """:func:`cone_table` of the ring (base, u, v, n_axes) for ``axes`` (a tuple), its arrays read only:
    a robot's ring, range and gazes change seldom, so its selections share their tables."""
    off, dirs, norm, parent = offset_cube(int(np.floor(r_voxels + _TOL)))
    wanted = np.zeros(n_axes, dtype=np.bool_)
    wanted[list(axes)] = True
    ring = GazeRing(*(np.array(x, dtype=np.float64) for x in (base, u, v)), int(n_axes))
    tangents = np.tan(fields) if fields is not None else np.full(2, np.inf)
    starts, members, ppos, flag = _build(dirs, norm, parent, off[:, 2].copy(), r_voxels * (1 + _TOL), ring.base, ring.u,
                                         ring.v, int(n_axes), wanted, np.cos(alpha), with_ancestors, dz_lo, dz_hi,
                                         camera_frames(ring), fields is not None, *tangents)
    table = ConeTable(starts, _gather(off, members), ppos, flag, with_ancestors)
    for arr in (table.starts, table.offsets, table.parent, table.in_cone):
        arr.setflags(write=False)
    return table


_teammate_tabulated = lru_cache(maxsize=TEAMMATE_TABLES)(_tabulated.__wrapped__)


def cone_sums(table: ConeTable, origins, axes, weights, bits=None, blocked=None):
    """Sum dense weights over the visible region of each viewpoint (eqs. 15, 17 and 9 at once).

    Parameters
    ----------
    table : ConeTable
    origins : (N, 3) int array
        Apex voxel of each viewpoint, as indices into the dense box.
    axes : (N,) int array
        Gaze axis of each viewpoint (an index into the table's ring).
    weights : (K, X, Y, Z) float array
        Per-voxel quantities to sum (e.g. H(C_l), or H(C_l)·[l ∈ W_i]).
    bits : (X, Y, Z) integer array, optional
        Per-voxel bit flags to OR over each region (e.g. which teammates' bodies, as
        :func:`~entromap.explore.team_region.flag_dtype` types them).
    blocked : (X, Y, Z) bool array, optional
        Voxels that hide what lies behind them; given, regions are occlusion-aware.

    Returns
    -------
    sums : (N, K) float64
    flags : (N,) int64
    counts : (N,) int64
        Number of visible voxels inside the box.
    """
    weights = np.ascontiguousarray(weights, dtype=np.float64)
    shape = weights.shape[1:]
    occlusion = blocked is not None
    if occlusion and not table.with_ancestors:
        raise ValueError("occlusion-aware sums need a ConeTable built with_ancestors=True")
    bits = np.zeros(shape, dtype=np.uint8) if bits is None else np.ascontiguousarray(bits)
    if bits.dtype.kind not in "iu":
        raise TypeError(f"bits must be integer flags, got {bits.dtype}")
    origins = np.ascontiguousarray(origins, dtype=np.int64).reshape(-1, 3)
    sums = np.zeros((len(origins), len(weights)))
    flags, counts = np.zeros(len(origins), dtype=np.int64), np.zeros(len(origins), dtype=np.int64)
    axes = np.ascontiguousarray(axes, dtype=np.int64).reshape(-1)
    if occlusion:
        order, after = table.ray_tree
        deal(_seen_sums, table.starts, table.offsets, order, after, table.in_cone, origins, axes, weights, bits,
             np.ascontiguousarray(blocked, dtype=np.bool_), max(table.max_length, 1), sums, flags, counts)
    else:
        deal(_cone_sums, table.starts, table.offsets, table.in_cone, origins, axes, weights, bits, sums, flags,
             counts)
    return sums, flags, counts


def cone_mask(table: ConeTable, origin, axis: int, shape, blocked=None) -> np.ndarray:
    """The dense membership mask of one viewpoint's visible region (eq. 15) over a box of ``shape``.

    ``origin`` (3,) is the apex voxel as an index into the box (it may lie outside).
    """
    occlusion = blocked is not None
    if occlusion and not table.with_ancestors:
        raise ValueError("occlusion-aware masks need a ConeTable built with_ancestors=True")
    blocked = np.zeros(tuple(shape), dtype=np.bool_) if blocked is None else np.ascontiguousarray(blocked, np.bool_)
    return _cone_mask(table.starts, table.offsets, table.parent, table.in_cone,
                      np.asarray(origin, dtype=np.int64), int(axis), blocked, occlusion, max(table.max_length, 1))


_largest_cube: list = []
"""(n, cube) of the largest n tabulated so far: a smaller cube is its prefix."""


def offset_cube(n: int):
    """Offsets of Chebyshev norm <= n ordered by Chebyshev then Euclidean norm: unit directions,
    norms and parents. Parents are strictly closer than their children, so every ball
    around the apex is closed under parent.

    The order (stable, from the offsets' lexicographic order) puts the (2n + 1)³ offsets of norm
    <= n first for any larger cube, parents included, so one cube of the largest range serves every
    range (the teammates' ranges differ, and a cube of 4 m at 0.1 m takes milliseconds to sort)."""
    if not _largest_cube or _largest_cube[0][0] < n:
        _largest_cube[:] = [(n, sorted_cube(n))]
    size = (2 * n + 1) ** 3
    return tuple(a[:size] for a in _largest_cube[0][1])


def sorted_cube(n: int):
    """:func:`offset_cube` of range ``n``, built."""
    ax = np.arange(-n, n + 1)
    off = np.stack(np.meshgrid(ax, ax, ax, indexing="ij"), axis=-1).reshape(-1, 3)
    norm = np.linalg.norm(off, axis=1)
    cheb = np.abs(off).max(axis=1)
    order = np.lexsort((norm, cheb))
    off, norm, cheb = off[order], norm[order], cheb[order]
    lookup = np.full((2 * n + 1,) * 3, -1, dtype=np.int64)
    lookup[tuple((off + n).T)] = np.arange(len(off))
    scale = np.divide(cheb - 1, cheb, out=np.zeros(len(off)), where=cheb > 0)
    parent = lookup[tuple((np.floor(off * scale[:, None] + 0.5).astype(np.int64) + n).T)]
    parent[0] = -1
    dirs = np.divide(off, norm[:, None], out=np.zeros(off.shape), where=norm[:, None] > 0)
    off = np.ascontiguousarray(off)
    for arr in (off, dirs, norm, parent):
        arr.setflags(write=False)
    return off, dirs, norm, parent


@numba.njit(cache=True)
def _axis_range(d, base, u, v, n_dirs, cos_a):
    """First axis and number of axes (β_d) whose cone holds unit direction d."""
    a = d[0] * base[0] + d[1] * base[1] + d[2] * base[2]
    cu = d[0] * u[0] + d[1] * u[1] + d[2] * u[2]
    cv = d[0] * v[0] + d[1] * v[1] + d[2] * v[2]
    rad = np.sqrt(cu * cu + cv * cv)
    need = cos_a - a - 1e-9
    if rad <= need:
        return 0, 0
    if -rad >= need:
        return 0, n_dirs
    half = np.arccos(need / rad)
    step = 2 * np.pi / n_dirs
    psi = np.arctan2(cv, cu)
    first = np.int64(np.ceil((psi - half) / step))
    count = np.int64(np.floor((psi + half) / step)) - first + 1
    return first, max(0, min(count, n_dirs))


@numba.njit(cache=True)
def _build(dirs, norm, parent, dz, r_max, base, u, v, n_dirs, wanted, cos_a, ancestors, dz_lo, dz_hi, frames,
           fields, tan_h, tan_v):
    n_s = dirs.shape[0]
    first = np.zeros(n_s, dtype=np.int64)
    count = np.zeros(n_s, dtype=np.int64)
    for s in range(n_s):
        if s == 0:
            count[s] = n_dirs            # the apex belongs to every cone
        elif norm[s] <= r_max and dz_lo <= dz[s] <= dz_hi:
            first[s], count[s] = _axis_range(dirs[s], base, u, v, n_dirs, cos_a)
    if not ancestors:
        sizes = np.zeros(n_dirs, dtype=np.int64)
        for s in range(n_s):
            for t in range(count[s]):
                d = (first[s] + t) % n_dirs
                if wanted[d] and _framed(s, dirs, frames[d], fields, tan_h, tan_v):
                    sizes[d] += 1
        starts = np.zeros(n_dirs + 1, dtype=np.int64)
        for d in range(n_dirs):
            starts[d + 1] = starts[d] + sizes[d]
        members = np.empty(starts[n_dirs], dtype=np.int64)
        cursor = starts[:-1].copy()
        for s in range(n_s):                       # ascending s keeps each list ordered outwards
            for t in range(count[s]):
                d = (first[s] + t) % n_dirs
                if wanted[d] and _framed(s, dirs, frames[d], fields, tan_h, tan_v):
                    members[cursor[d]] = s
                    cursor[d] += 1
        return starts, members, np.full(len(members), -1, dtype=np.int64), np.ones(len(members), dtype=np.bool_)
    # With ancestors: per axis, mark the cone, close it under parent (parents precede
    # children), then list the marked offsets in order.
    inside = np.zeros((n_dirs, n_s), dtype=np.bool_)
    for s in range(n_s):
        for t in range(count[s]):
            d = (first[s] + t) % n_dirs
            inside[d, s] = _framed(s, dirs, frames[d], fields, tan_h, tan_v)
    need = np.zeros(n_s, dtype=np.bool_)
    pos = np.full(n_s, -1, dtype=np.int64)
    members_l, ppos_l, flag_l = [0], [0], [True]      # numba types a list by its first item
    members_l.clear(), ppos_l.clear(), flag_l.clear()
    starts = np.zeros(n_dirs + 1, dtype=np.int64)
    for d in range(n_dirs):
        if wanted[d]:
            need[:] = inside[d]
            for s in range(n_s - 1, 0, -1):
                if need[s]:
                    need[parent[s]] = True
            for s in range(n_s):
                if need[s]:
                    pos[s] = len(members_l)
                    members_l.append(s)
                    ppos_l.append(pos[parent[s]] if s > 0 else -1)
                    flag_l.append(inside[d, s])
        starts[d + 1] = len(members_l)
    return starts, np.array(members_l, dtype=np.int64), np.array(ppos_l, dtype=np.int64), np.array(flag_l)


@numba.njit(cache=True, inline="always")
def _framed(s, dirs, frame, fields, tan_h, tan_v):
    """Whether offset ``s`` of a cone's axis stays in its region: the apex (s = 0) always, any offset of
    the cone, and of a frustum those in the camera's fields."""
    return s == 0 or not fields or _in_fields(dirs[s], frame, tan_h, tan_v)


@numba.njit(cache=True, inline="always")
def _in_fields(d, frame, tan_h, tan_v):
    """Whether unit direction d lies in the fields of the camera of ``frame`` (axis, side, up)."""
    ahead = d[0] * frame[0, 0] + d[1] * frame[0, 1] + d[2] * frame[0, 2]
    side = d[0] * frame[1, 0] + d[1] * frame[1, 1] + d[2] * frame[1, 2]
    up = d[0] * frame[2, 0] + d[1] * frame[2, 1] + d[2] * frame[2, 2]
    return ahead > 0 and abs(side) <= tan_h * ahead + _TOL and abs(up) <= tan_v * ahead + _TOL


@numba.njit(cache=True)
def _gather(offsets, members):
    out = np.empty((len(members), 3), dtype=np.int64)
    for k in range(len(members)):
        out[k, 0], out[k, 1], out[k, 2] = offsets[members[k], 0], offsets[members[k], 1], offsets[members[k], 2]
    return out


@numba.njit(cache=True)
def _visibility(s0, s1, offsets, ppos, flag, ox, oy, oz, blocked, occlusion, use):
    """Mark in ``use`` the entries of one viewpoint's list that are in the cone, in the box and seen."""
    nx, ny, nz = blocked.shape
    _light(s0, s1, offsets, ppos, ox, oy, oz, blocked, occlusion, use)
    for k in range(s0, s1):
        i, j, l = ox + offsets[k, 0], oy + offsets[k, 1], oz + offsets[k, 2]
        inside = 0 <= i < nx and 0 <= j < ny and 0 <= l < nz
        use[k - s0] = 1 if (use[k - s0] > 0 and flag[k] and inside) else 0


@numba.njit(cache=True, inline="always")
def _light(s0, s1, offsets, ppos, ox, oy, oz, blocked, occlusion, use):
    """Follow the ray tree of one viewpoint's list: ``use`` 0 for an unseen entry, 1 for a seen one
    that blocks, 2 for a seen one that passes light. An entry is seen when its parent is seen and
    does not block; the apex (the sensor's own voxel) never blocks."""
    nx, ny, nz = blocked.shape
    for k in range(s0, s1):
        i, j, l = ox + offsets[k, 0], oy + offsets[k, 1], oz + offsets[k, 2]
        inside = 0 <= i < nx and 0 <= j < ny and 0 <= l < nz
        p = ppos[k]
        if occlusion and not (p < 0 or use[p - s0] == 2):
            use[k - s0] = 0
            continue
        use[k - s0] = 1 if (occlusion and inside and p >= 0 and blocked[i, j, l]) else 2


@numba.njit(cache=True, nogil=True)
def _cone_sums(starts, offsets, flag, origins, axes, weights, bits, sums, flags, counts, first, step):
    """:func:`cone_sums` without occlusion of the viewpoints first, first + step, ...
    (:func:`entromap.cores.deal`)."""
    for n in range(first, origins.shape[0], step):
        s0, s1 = starts[axes[n]], starts[axes[n] + 1]
        ox, oy, oz = origins[n, 0], origins[n, 1], origins[n, 2]
        flags[n], counts[n] = _or_inside(s0, s1, offsets, flag, ox, oy, oz, bits)
        for w in range(weights.shape[0]):
            sums[n, w] = _sum_inside(s0, s1, offsets, flag, ox, oy, oz, weights[w])


@numba.njit(cache=True, nogil=True)
def _seen_sums(starts, offsets, order, after, flag, origins, axes, weights, bits, blocked, maxlen, sums, flags, counts,
               first, step):
    """:func:`cone_sums` with occlusion: a depth-first walk of each cone's ray tree marks what it sees,
    skipping the subtree of every covered voxel it meets (hidden, unread), then the seen entries are
    summed in the list's order, outwards from the apex, so the sums do not depend on the walk's order
    (a kernel of its own: in one kernel with :func:`_cone_sums` it made the sums without occlusion
    about a tenth slower)."""
    seen = np.zeros(maxlen, dtype=np.int64)            # the view (n + 1) that last saw each entry
    nx, ny, nz = blocked.shape
    for n in range(first, origins.shape[0], step):
        s0, s1 = starts[axes[n]], starts[axes[n] + 1]
        ox, oy, oz = origins[n, 0], origins[n, 1], origins[n, 2]
        q = s0
        while q < s1:
            k = order[q]
            seen[k - s0] = n + 1
            i, j, l = ox + offsets[k, 0], oy + offsets[k, 1], oz + offsets[k, 2]
            inside = 0 <= i < nx and 0 <= j < ny and 0 <= l < nz
            q = after[q] if (inside and q > s0 and blocked[i, j, l]) else q + 1   # the apex never blocks
        acc, count = np.int64(0), 0
        for k in range(s0, s1):
            if seen[k - s0] == n + 1 and flag[k]:
                i, j, l = ox + offsets[k, 0], oy + offsets[k, 1], oz + offsets[k, 2]
                if 0 <= i < nx and 0 <= j < ny and 0 <= l < nz:
                    acc |= bits[i, j, l]
                    count += 1
                    for w in range(weights.shape[0]):
                        sums[n, w] += weights[w, i, j, l]
        flags[n], counts[n] = acc, count


@numba.njit(cache=True)
def _ray_tree(starts, parent):
    """:attr:`ConeTable.ray_tree`: parents precede their children in each list, so counting children
    and a stack give the depth-first order."""
    order, after = np.empty(len(parent), np.int64), np.empty(len(parent), np.int64)
    n_children, first_child = np.zeros(len(parent), np.int64), np.zeros(len(parent) + 1, np.int64)
    children = np.empty(len(parent), np.int64)
    for k in range(len(parent)):
        if parent[k] >= 0:
            n_children[parent[k]] += 1
    for k in range(len(parent)):
        first_child[k + 1] = first_child[k] + n_children[k]
    fill = first_child[:-1].copy()
    for k in range(len(parent)):                        # ascending: each node's children in list order
        if parent[k] >= 0:
            children[fill[parent[k]]] = k
            fill[parent[k]] += 1
    stack = np.empty(len(parent), np.int64)
    for d in range(len(starts) - 1):
        q, top = starts[d], 0
        for root in range(starts[d], starts[d + 1]):
            if parent[root] >= 0:
                continue
            stack[0], top = root, 1
            while top > 0:
                top -= 1
                k = stack[top]
                order[q] = k
                q += 1
                for c in range(first_child[k + 1] - 1, first_child[k] - 1, -1):   # pushed last first
                    stack[top] = children[c]
                    top += 1
    size = np.ones(len(parent), np.int64)
    for k in range(len(parent) - 1, -1, -1):            # children after parents: sizes from the leaves
        if parent[k] >= 0:
            size[parent[k]] += size[k]
    for q in range(len(parent)):
        after[q] = q + size[order[q]]
    return order, after


# One pass per quantity keeps each accumulator in a register.
@numba.njit(cache=True, inline="always")
def _or_inside(s0, s1, offsets, flag, ox, oy, oz, bits):
    nx, ny, nz = bits.shape
    acc, count = np.int64(0), 0
    for k in range(s0, s1):
        i, j, l = ox + offsets[k, 0], oy + offsets[k, 1], oz + offsets[k, 2]
        if 0 <= i < nx and 0 <= j < ny and 0 <= l < nz and flag[k]:
            acc |= bits[i, j, l]
            count += 1
    return acc, count


@numba.njit(cache=True, inline="always")
def _sum_inside(s0, s1, offsets, flag, ox, oy, oz, weight):
    nx, ny, nz = weight.shape
    acc = 0.0
    for k in range(s0, s1):
        i, j, l = ox + offsets[k, 0], oy + offsets[k, 1], oz + offsets[k, 2]
        if 0 <= i < nx and 0 <= j < ny and 0 <= l < nz and flag[k]:
            acc += weight[i, j, l]
    return acc


@numba.njit(cache=True)
def _cone_mask(starts, offsets, ppos, flag, origin, axis, blocked, occlusion, maxlen):
    out = np.zeros(blocked.shape, dtype=np.bool_)
    use = np.empty(maxlen, dtype=np.int8)
    s0, s1 = starts[axis], starts[axis + 1]
    _visibility(s0, s1, offsets, ppos, flag, origin[0], origin[1], origin[2], blocked, occlusion, use)
    for k in range(s0, s1):
        if use[k - s0]:
            out[origin[0] + offsets[k, 0], origin[1] + offsets[k, 1], origin[2] + offsets[k, 2]] = True
    return out
