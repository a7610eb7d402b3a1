"""Frontiers between the known free space and the unobserved, and the viewpoints that look at them.

A frontier voxel of Γ (Yamauchi 1998) is an observed, probably free voxel of
the sensor's plane next to an unobserved one; the frontier baselines go to
them and look across. In 3-D the frontier is wider: every unobserved voxel
next to an observed, probably free one, above or below the plane too.
:func:`view_frontier` finds, anywhere in the robot's map, the place the robot
can reach from which its camera sees most of those — what every strategy
falls back on when it finds nothing else to do. A robot for which that too
finds nothing is done.
"""
from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np

from entromap.explore.context import SelectionContext
from entromap.explore.gradient import gaze_direction
from entromap.explore.plane import project_on_plane
from entromap.explore.places import PlaceScorer, best_heading, standing_places
from entromap.explore.region import grown_box
from entromap.explore.sight import blocking_distance
from entromap.explore.team import body_mask
from entromap.explore.viewpoint import Viewpoint
from entromap.geometry import pack_keys
from entromap.sensor_model import PRIOR_COVERAGE

CLEAR_RHO = 0.5
"""A target is reachable when ρ (eq. 30) is at least this: the straight sweep to it
crosses no voxel believed covered (:meth:`SensorModel.covered`), only free or unobserved ones, and
no teammate's body (ρ = 0)."""

# In-plane grid neighbours of a voxel (4-connectivity on a level Γ).
_NEIGHBOURS = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]], dtype=np.int64)


class Frontiers(NamedTuple):
    """Frontier voxels among the candidates, with the gaze towards the unobserved side."""

    which: np.ndarray   # (n,) candidate numbers (rows of ctx.candidates)
    gaze: np.ndarray    # (n, 3) unit directions in Γ


def frontiers(ctx: SelectionContext) -> Frontiers:
    """Frontier voxels on Γ: known free candidates with an unobserved grid neighbour in the plane.

    A candidate l is a frontier voxel when it has been observed and is not
    believed covered (:meth:`entromap.VoxelMap.observed_covered`), and one of
    its four horizontal neighbours l ± x̂, l ± ŷ has not been observed [1]_.
    Its gaze is the mean direction to those
    neighbours, projected on Γ; where they cancel (unobserved on opposite
    sides) it is the candidate's :attr:`~SelectionContext.gaze`.
    """
    loc = ctx.candidates.local
    at = tuple(loc.T)
    known_free = ctx.observed[at] & ~ctx.covered[at]
    # The region reaches r beyond the farthest candidate, so padding only stands in
    # for neighbours beyond the grid's bounds, which are no voxels.
    unknown = np.pad(~ctx.observed, ((1, 1), (1, 1), (0, 0)), constant_values=False)
    nb = loc[:, None, :] + _NEIGHBOURS[None] + np.array([1, 1, 0])
    beside = unknown[nb[..., 0], nb[..., 1], nb[..., 2]]                  # (N, 4)
    which = np.flatnonzero(known_free & beside.any(axis=1))
    toward = gaze_direction(project_on_plane(beside[which] @ _NEIGHBOURS, ctx.p, ctx.q))
    undefined = ~toward.any(axis=1)
    toward[undefined] = ctx.gaze[which[undefined]]
    return Frontiers(which, toward)


def reachable(ctx: SelectionContext, which, gaze=None) -> tuple[np.ndarray, np.ndarray]:
    """Which candidates ``which`` a robot may go to, and their ρ (eq. 30, teammates as obstacles).

    On ``ExploreParams.path = "planned"``: those the planner finds a path to
    (gazing at ``gaze``, as in :meth:`SelectionContext.cone_sums`), whose ρ
    is then at least :data:`CLEAR_RHO` (the path keeps out of covered voxels).

    On ``"straight"``: a target is reachable when the body swept along the straight path to it
    (the body's radius + the parameters' ``standoff_m``, as in ρ)
    meets no probably covered voxel, no teammate and nothing beyond the
    bounds: ρ >= :data:`CLEAR_RHO`. What the body already overlaps where it
    stands (covered voxels, a teammate's announced body) is let pass, so that
    a robot closer than the standoff to an obstacle or a teammate can leave.
    """
    keep, rho, _ = reachable_ways(ctx, which, gaze)
    return keep, rho


def reachable_ways(ctx: SelectionContext, which, gaze=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`reachable`, and the length of the way to each candidate (:meth:`SelectionContext.travel`;
    inf where there is none), the planned path found once for both."""
    which = np.asarray(which, dtype=np.int64)
    if len(which) == 0:
        return np.zeros(0, dtype=bool), np.zeros(0), np.zeros(0)
    if ctx.params.path == "planned":
        rho, travel = ctx.planned_ways(which, gaze)
        return rho >= CLEAR_RHO, rho, travel
    x = ctx.pose.position
    cx = (np.arange(ctx.shape[0]) + ctx.lo[0] + 0.5) * ctx.voxel_size
    cy = (np.arange(ctx.shape[1]) + ctx.lo[1] + 0.5) * ctx.voxel_size
    here = (cx[:, None] - x[0]) ** 2 + (cy[None, :] - x[1]) ** 2 <= ctx.clearance_radius ** 2
    coverage = np.where(here[:, :, None], np.minimum(ctx.expected_coverage, PRIOR_COVERAGE), ctx.expected_coverage)
    bodies = np.where(here[:, :, None], 0, ctx.team_bodies)
    rho = ctx.reachability(which, teammates=True, coverage=coverage, bodies=bodies)
    return rho >= CLEAR_RHO, rho, ctx.travel(which, gaze)


class Targets(NamedTuple):
    """Viewpoints from which the robot looks at frontier voxels."""

    which: np.ndarray      # (n,) candidate numbers of the viewpoints
    gaze: np.ndarray       # (n, 3) unit gazes in Γ, at the frontier's unobserved side
    frontier: np.ndarray   # (n,) candidate numbers of the frontier voxels they look at
    rho: np.ndarray        # (n,) ρ (eq. 30) of the path to each viewpoint
    distance: np.ndarray   # (n,) length of the way there, m (SelectionContext.travel)


def frontier_targets(ctx: SelectionContext) -> Targets:
    """Where to look at each frontier voxel from: itself, or the nearest reachable spot behind it.

    For frontier voxel f (:func:`frontiers`) with gaze ĝ, the viewpoint is the
    first of the candidates at w(f) − d·ĝ, d = 0, ε, 2ε, … up to the body's
    diameter, that is :func:`reachable` gazing at ĝ: the robot drives to the
    frontier, stopping short where it has no room, and looks across it.
    Frontiers with no such viewpoint, or hidden from it behind a probably
    covered voxel (:func:`clear_sight`), are left out.
    """
    found = frontiers(ctx)
    back = np.arange(int(np.floor(2 * ctx.clearance_radius / ctx.voxel_size + 1e-9)) + 1) * ctx.voxel_size
    spots = ctx.candidates.centres[found.which][:, None, :] - back[None, :, None] * found.gaze[:, None, :]
    number = candidate_at(ctx, spots.reshape(-1, 3)).reshape(len(found.which), len(back))
    gazes = np.repeat(found.gaze[:, None, :], len(back), axis=1)
    ok = np.zeros(number.shape, dtype=bool)
    rho, travel = np.zeros(number.shape), np.full(number.shape, np.inf)
    valid = number >= 0
    ok[valid], rho[valid], travel[valid] = reachable_ways(ctx, number[valid], gazes[valid])
    rows = np.flatnonzero(ok.any(axis=1))
    first = np.argmax(ok[rows], axis=1)
    which = number[rows, first]
    # Backing off must not put a probably covered voxel between the robot and the frontier
    # (a stray free voxel inside an obstacle makes a frontier no viewpoint can see).
    seen = clear_sight(ctx, ctx.candidates.centres[which], ctx.candidates.centres[found.which[rows]])
    rows, which, first = rows[seen], which[seen], first[seen]
    return Targets(which, found.gaze[rows], found.which[rows], rho[rows, first], travel[rows, first])


def clear_sight(ctx: SelectionContext, starts, ends) -> np.ndarray:
    """Whether each segment from ``starts`` to ``ends`` (N, 3) crosses no probably covered voxel (E[C] > 1/2).

    The segments are sampled every quarter voxel; points outside the
    context's region count as blocking.
    """
    starts = np.asarray(starts, dtype=np.float64).reshape(-1, 3)
    ends = np.asarray(ends, dtype=np.float64).reshape(-1, 3)
    if len(starts) == 0:
        return np.zeros(0, dtype=bool)
    n = max(int(np.ceil(4 * np.linalg.norm(ends - starts, axis=1).max() / ctx.voxel_size)), 1)
    t = np.arange(1, n + 1) / n
    pts = starts[:, None, :] + t[None, :, None] * (ends - starts)[:, None, :]
    loc, inside = _in_region(ctx, pts.reshape(-1, 3))
    covered = np.ones(len(loc), dtype=bool)
    covered[inside] = ctx.covered[tuple(loc[inside].T)]
    return ~covered.reshape(len(starts), n).any(axis=1)


def candidate_at(ctx: SelectionContext, points) -> np.ndarray:
    """The candidate number of the voxel holding each point (N, 3), or −1 where that is no candidate."""
    lookup = np.full(ctx.shape, -1, dtype=np.int64)
    lookup[tuple(ctx.candidates.local.T)] = np.arange(len(ctx.candidates.index))
    loc, inside = _in_region(ctx, points)
    out = np.full(len(loc), -1, dtype=np.int64)
    out[inside] = lookup[tuple(loc[inside].T)]
    return out


def _in_region(ctx: SelectionContext, points) -> tuple[np.ndarray, np.ndarray]:
    """Indices into the context's dense arrays of the voxels holding ``points`` (N, 3), and which lie inside."""
    loc = ctx.grid.index(np.asarray(points, dtype=np.float64).reshape(-1, 3)) - ctx.lo
    return loc, np.all((loc >= 0) & (loc < np.array(ctx.shape)), axis=1)


def map_radius(m, position) -> float:
    """Distance from ``position`` to the farthest corner of a bounded map's volume, or to the
    farthest observed voxel of an unbounded one, m: a search radius that covers the whole map."""
    x = np.asarray(position, dtype=np.float64)
    if m.grid.bounds is not None:
        corners = np.array(np.meshgrid(*m.grid.bounds.T, indexing="ij")).reshape(3, -1).T
    else:
        corners = m.grid.centre(m.observed_indices())
    return float(np.linalg.norm(corners - x, axis=1).max(initial=0.0)) + m.voxel_size


def map_box(m, r: float):
    """The candidates' box of a search over the whole map: its observed voxels' box grown by range ``r``
    (m), or None (all of Γ) while none is observed. A view from farther out sees only unobserved voxels,
    as one on the box's edge does, by a longer way through unobserved space (ρ ≤ ½, eq. 30, on both);
    and the region the search reads spans only this box grown by r, not the whole floor."""
    box = m.observed_box()
    return None if box is None else grown_box(box, r / m.voxel_size)


def cone_voxels(ctx: SelectionContext) -> float:
    """|V(r, α)| / ε³: the number of voxels of a whole visible cone (eq. 12), (2π/3)(1 − cos α)(r/ε)³.

    Dividing a count of voxels in a view by it gives a share in [0, 1] (a
    view clipped by the mapped volume holds fewer), the scale of the paper's
    normalised gradient (eq. 27) against which κ (eq. 33) is set.
    """
    return 2.0 * np.pi / 3.0 * (1.0 - np.cos(ctx.alpha)) * (ctx.r / ctx.voxel_size) ** 3


MAX_TARGETS = 2000
"""Frontier voxels tried at most (evenly thinned in key order beyond): views of a large unexplored
hall see hundreds of them, and the choice needs only whether a place sees some."""

FACES = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], dtype=np.int64)
"""The six face neighbours of a voxel, as index offsets."""


class Frontier3D(NamedTuple):
    """The 3-D frontier of a context's region."""

    local: np.ndarray      # (T, 3) indices into the context's dense arrays of the unobserved voxels
    gradient: np.ndarray   # (T,) their normalised entropy gradient towards the known free side (eq. 27)


def frontier_voxels(ctx: SelectionContext) -> Frontier3D:
    """Unobserved voxels with an observed, probably free face neighbour n, and their gradient
    ‖∇H‖_N = (H(l) − H(n)) / (√2 log2 b) (eq. 27 along one axis, the largest over such n)."""
    local, drop = frontier_drops(ctx.observed, ctx.observed & ~ctx.covered, ctx.entropy, FACES)
    return Frontier3D(local, drop / (np.sqrt(2.0) * np.log2(ctx.map.bins)))


@numba.njit(cache=True, nogil=True)
def frontier_drops(observed, free, entropy, faces):
    """The unobserved voxels (indices (T, 3), C order) with a ``free`` face neighbour n, and their largest
    H(l) − H(n) over such n. Each free voxel hands its drop to its unobserved neighbours, then one pass
    gathers them: the work is the free voxels' and one sweep of the region, where whole-array shifts
    moved the region's bytes for every face (a whole-map fallback's region is the floor's)."""
    nx, ny, nz = observed.shape
    drop = np.full(observed.shape, -np.inf)
    for i in range(nx):
        for j in range(ny):
            for k in range(nz):
                if free[i, j, k]:
                    for f in range(faces.shape[0]):
                        a, b, c = i - faces[f, 0], j - faces[f, 1], k - faces[f, 2]
                        if 0 <= a < nx and 0 <= b < ny and 0 <= c < nz and not observed[a, b, c]:
                            drop[a, b, c] = max(drop[a, b, c], entropy[a, b, c] - entropy[i, j, k])
    found = 0
    for value in drop.ravel():
        found += value > -np.inf
    local = np.empty((found, 3), dtype=np.int64)
    drops = np.empty(found)
    n = 0
    for i in range(nx):
        for j in range(ny):
            for k in range(nz):
                if drop[i, j, k] > -np.inf:
                    local[n, 0], local[n, 1], local[n, 2] = i, j, k
                    drops[n] = drop[i, j, k]
                    n += 1
    return local, drops


def view_frontier(ctx: SelectionContext, coordinate: bool, sensor_range: float | None = None) -> Viewpoint | None:
    """Beyond the paper: the nearest place in all the map from which the camera sees the 3-D frontier.

    The places are the floor cells the robot's planner reaches with room for its
    body (:func:`~entromap.explore.places.standing_places`), with the sensor at its current
    height, rated by :class:`~entromap.explore.places.PlaceScorer`; a frontier voxel
    (:func:`frontier_search`) is seen from one when it
    lies within ``sensor_range`` (r by default) and the camera's vertical field (at the heading that faces it:
    the platform turns) with a line of sight crossing no probably covered voxel
    (:mod:`entromap.explore.sight`). The place maximises eq. (33)'s argument
    with the frontier's gradient, scaled by how much of a view the frontier
    fills: max ‖∇H‖_N of the n frontier voxels it sees (eq. 27) · min(1, n / A) ·
    ρ (eq. 30, along the path) − κ·ϑ (eq. 32, the path's length), with
    A = π (r tan α / ε)² the voxels across a view at range r; the nearest wins
    ties, and the robot gazes where its camera's horizontal field holds most of
    them (those are what it goes to see). (So a
    pocket of a few unseen voxels is worth less than refining a view nearby,
    a doorway onto an unexplored room more.) With
    ``coordinate``, frontier voxels in a teammate's announced visible region W_i
    (eq. 18) are left to it while others remain; the context's ``ignore`` (packed
    voxel keys) are left out — voxels the robot went to see and could not —, and so is what
    the teammates' bodies stand on (:func:`standing_bodies`). None when no
    place sees any.
    """
    reach = ctx.r if sensor_range is None else float(sensor_range)
    # the same planner on bounds; the region holds every line of sight within reach of the frontier
    whole = ctx.widened(max(ctx.r, map_radius(ctx.map, ctx.pose.position)), search_box=map_box(ctx.map, reach))
    local, grad = frontier_search(whole, coordinate)
    if len(local) == 0:
        return None
    places = standing_places(whole.path_field, ctx.pose.position[2], ctx.r)
    lo, hi = sight_box(local, reach / whole.voxel_size, whole.shape)
    scorer = PlaceScorer(whole.grid.centre(local + whole.lo), grad,
                         blocking_distance(whole.covered[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]]),
                         (whole.lo + lo) * whole.voxel_size, whole.voxel_size, reach, ctx.body.elevation_range(),
                         ctx.r, ctx.alpha, ctx.params.kappa)
    best = scorer.best(places)
    if best is None:
        return None
    k, value, chosen_gradient, share = best
    spot = places.spots[k]
    gaze, seen = best_heading(spot, scorer.targets, scorer.seen_from(spot), ctx.body.horizontal_half_fov_rad, ctx.p)
    # the terms the place was chosen by: value = gradient · share · ρ − κ · cost
    terms = {"gradient": chosen_gradient, "share": share, "rho": float(places.rho[k]), "cost": float(places.cost[k]),
             "distance_m": float(places.distance[k]), "frontier_voxels": float(seen.sum()), "fallback": 1.0}
    return whole.viewpoint_from(spot[:2], gaze, value, terms, pack_keys(local[seen] + whole.lo))


def sight_box(targets, reach_voxels: float, shape) -> tuple[np.ndarray, np.ndarray]:
    """The index box (lo, hi) of the region holding every line of sight to ``targets`` (T, 3) from within
    ``reach_voxels``: their bounding box grown by the reach. A line between two points of a box stays in
    it, and a blocking voxel outside it can lie on none, so the blocking distances need only this box
    (a whole-map fallback's region is the floor's; its frontier, the part seen so far)."""
    lo, hi = grown_box((targets.min(axis=0), targets.max(axis=0) + 1), reach_voxels + 1)
    return np.maximum(lo, 0), np.minimum(hi, shape)


def frontier_search(whole: SelectionContext, coordinate: bool) -> Frontier3D:
    """The frontier search of :func:`view_frontier`: the frontier voxels (region indices) worth a view
    and their gradients, the steepest first, at most :data:`MAX_TARGETS` of them; ``coordinate`` as there."""
    local, grad = frontier_voxels(whole)
    keep = np.ones(len(local), dtype=bool)
    if len(local) and whole.teammates:
        keep &= ~standing_bodies(whole)[tuple(local.T)]
    if len(local):
        keep &= ~whole.ignored[tuple(local.T)]
    if coordinate and keep.any():
        announced = whole.team_visible[tuple(local.T)]
        if not announced[keep].all():
            keep &= ~announced
    order = np.argsort(-grad[keep], kind="stable")      # the steepest first
    local, grad = local[keep][order], grad[keep][order]
    if len(local) > MAX_TARGETS:
        thin = np.sort(np.linspace(0, len(local) - 1, MAX_TARGETS).astype(np.int64))
        local, grad = local[thin], grad[thin]
    return Frontier3D(local, grad)


def standing_bodies(ctx: SelectionContext) -> np.ndarray:
    """The voxels (bool, over the context's region) of the teammates' bodies, a voxel wider than their
    radius, where they reported standing and where their announced viewpoints put them. Points on a
    teammate's body are dropped from every batch, so what it stands on stays unobserved until it moves
    on: without this, the space under a robot is frontier to its teammates, and two robots waiting for
    each other's spots deadlock."""
    out = np.zeros(ctx.shape, dtype=bool)
    for mate in ctx.teammates if "rho" in ctx.team_terms else ():      # bodies in the way: ρ's part
        z = mate.pose.position[2]
        for x, y in (mate.position, ctx.body.base_of(mate.pose.position, mate.pose.yaw)):
            out |= body_mask(ctx.grid, ctx.lo, ctx.hi, (x, y, z), mate.body_radius + ctx.voxel_size, ctx.floor)
    return out
