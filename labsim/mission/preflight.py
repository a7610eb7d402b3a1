"""A mission's configuration checked against its world and this machine before anything runs.

``MissionConfig`` checks each setting alone; what needs the world (start
poses or room at its entrance, the voxel grid over its bounds) or the machine (memory) is checked here,
so a mission that cannot finish fails in its first second with one line.
"""
from __future__ import annotations

import os

from entromap.geometry import VoxelGrid
from labsim.entrance import EntranceCluster
from labsim.mission.config import MissionConfig
from labsim.robot import MAX_ROBOTS, scout_footprint
from labsim.world import WorldSpec, load_world

BYTES_PER_VOXEL = 3000
"""Peak resident memory per voxel of the world's bounds (ground truth, scorer, dense look-ups and
gradient fields): measured with 2 robots in the box world as 1.31 GB at 0.025 m (280 000 voxels) and
6.85 GB at 0.0125 m (2.24 M voxels), over 0.45 GB at 0.1 m (README, section Reliability)."""
BASE_BYTES = 500_000_000
"""Resident memory of a mission before its voxels: interpreter, PyBullet, numba kernels."""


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
    need = BASE_BYTES + BYTES_PER_VOXEL * grid.n_voxels
    have = available_memory()
    if have is not None and need > have:
        raise ValueError(f"voxel_size_m = {cfg.voxel_size_m:g} gives world {spec.name!r} {grid.n_voxels} voxels: "
                         f"a mission needs an estimated {need / 1e9:.1f} GB, {have / 1e9:.1f} GB is available "
                         f"(use larger voxels)")
    return spec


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
