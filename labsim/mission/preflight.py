"""A mission's configuration checked against its world and this machine before anything runs.

``MissionConfig`` checks each setting alone; what needs the world (start
poses or room at its entrance, the voxel grid over its bounds) or the machine (memory) is checked here,
so a mission that cannot finish fails in its first second with one line.
"""
from __future__ import annotations

import os

import numpy as np

from entromap.geometry import VoxelGrid
from labsim.entrance import EntranceCluster
from labsim.mission.config import MissionConfig
from labsim.robot import MAX_ROBOTS, scout_footprint
from labsim.world import CLEARANCE_RESOLUTION_M, WorldSpec, load_world

BASE_BYTES = 500_000_000
"""Resident memory of a mission before its world: interpreter, PyBullet, numba kernels (a 1-robot
mission in the 2.5 x 2.5 m box peaks at 0.42 GB)."""
BYTES_PER_VOXEL = 40
"""Per voxel of the world's bounds: the ground truth's coverage, the scorer's masks, the reachable
free volume and the transients that build them (bool and float64 arrays over the bounds)."""
BYTES_PER_CLEARANCE_CELL = 10
"""Per cell of the platform's floor clearance raster (1 cm cells): its float32 distances, the obstacle
mask they come from and the bool rasters of the floor the team can reach (the feature transform is
made a band of rows at a time)."""
BYTES_PER_ROBOT = 10_000_000
"""Per robot, whatever the world: its PyBullet body and range camera, its controller and planner."""
BYTES_PER_ROBOT_VOXEL = 36
"""Per robot and voxel it may observe (at most the bounds' voxels): its map (keys and counts, 12 bytes),
the host's record of what it measured (12 bytes) and the copy an update merges into."""


def mission_bytes(n_voxels: int, clearance_cells: int, robots: int) -> int:
    """The peak resident memory a mission is budgeted: :data:`BASE_BYTES` and the per-voxel, per-cell
    and per-robot terms above: an upper bound (measured with benchmarks/bench_scale.py, a generated
    50 x 30 x 3 m floor at 0.1 m, 4.5 M voxels and 15 M clearance cells, peaked at 0.82 GB with 8
    robots in 600 s with byte counts, budgeted 2.2 GB)."""
    return BASE_BYTES + n_voxels * (BYTES_PER_VOXEL + robots * BYTES_PER_ROBOT_VOXEL) \
        + clearance_cells * BYTES_PER_CLEARANCE_CELL + robots * BYTES_PER_ROBOT


def check_mission(cfg: MissionConfig) -> WorldSpec:
    """The mission's world, after checking that the team fits it and the grid fits memory (ValueError)."""
    spec = load_world(cfg.world)
    if cfg.robots > MAX_ROBOTS:
        raise ValueError(f"robots = {cfg.robots}, but the robots' markers (two-colour codes the ceiling camera "
                         f"tells apart) are unique for at most {MAX_ROBOTS} robots")
    if cfg.deploy.mode == "starts" and cfg.robots > len(spec.starts):
        raise ValueError(f"robots = {cfg.robots}, but world {spec.name!r} ({spec.path}) has start poses for "
                         f"{len(spec.starts)} robot(s) ([[starts]]); add start poses, or deploy the team from "
                         f"its entrance (deploy.mode = \"entrance\", --deploy entrance)")
    if cfg.deploy.mode == "entrance":
        try:
            EntranceCluster(spec, *scout_footprint(), cfg.deploy.gap_m).poses(cfg.robots)
        except ValueError as exc:
            raise ValueError(f"robots = {cfg.robots} do not fit at world {spec.name!r}'s entrance: {exc}") from None
    try:
        grid = VoxelGrid(cfg.voxel_size_m, spec.bounds)
    except ValueError as exc:
        raise ValueError(f"voxel_size_m = {cfg.voxel_size_m:g} does not suit world {spec.name!r}: {exc}") from None
    need = mission_bytes(grid.n_voxels, clearance_cells(spec.bounds), cfg.robots)
    have = available_memory()
    if have is not None and need > have:
        raise ValueError(f"voxel_size_m = {cfg.voxel_size_m:g} gives world {spec.name!r} {grid.n_voxels} voxels: "
                         f"a mission needs an estimated {need / 1e9:.1f} GB, {have / 1e9:.1f} GB is available "
                         f"(use larger voxels)")
    return spec


def clearance_cells(bounds, resolution_m: float = CLEARANCE_RESOLUTION_M) -> int:
    """Cells of the floor clearance raster over the bounds (:class:`labsim.clearance.ClearanceMap`)."""
    size = np.asarray(bounds, dtype=np.float64)[1, :2] - np.asarray(bounds, dtype=np.float64)[0, :2]
    return int(np.prod(np.ceil((size + 4 * resolution_m) / resolution_m)))


def available_memory() -> int | None:
    """Bytes of memory available to new allocations (Linux MemAvailable), None when unknown."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError):
        return None
