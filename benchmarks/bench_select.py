"""Time one viewpoint selection (eq. 33) in the paper's lab volume, term by term.

Setting: ε = 0.1 m, b = 128, bounds 4.1 x 4.4 x 0.7 m, r = 2 m, α = 0.5 rad,
three teammates that already hold the robot's three best viewpoints, a map
partly explored by synthetic 160x120 camera scans of the room's walls and
floor. Prints the median over repeats of each term's time and of the whole
call; the first, compiling call is timed separately.

    .venv/bin/python benchmarks/bench_select.py [--repeats 20]
"""
from __future__ import annotations

import entromap  # noqa: F401  (first: it keeps NumPy to the kernels missions are pinned with)
import argparse
import pathlib
import sys
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

from entromap import VoxelMap                                   # noqa: E402
from entromap.explore import (STRATEGIES, ExploreParams, Pose, SelectionContext,  # noqa: E402
                              Teammate, select_viewpoint)

ROOM = np.array([[0.0, 0.0, 0.0], [4.1, 4.4, 2.5]])   # walls and floor; the map keeps z < 0.7
BOUNDS = ((0.0, 0.0, 0.0), (4.1, 4.4, 0.7))
SENSOR_Z, PITCH = 0.35, 0.21                          # the Scout's rig, ~12° towards the floor


def camera_scan(pose: Pose, width=160, height=120, hfov=1.0) -> np.ndarray:
    """End points of a pinhole camera's rays on the room's walls and floor."""
    u = np.tan(np.linspace(-hfov / 2, hfov / 2, width))
    v = np.tan(np.linspace(-hfov / 2, hfov / 2, height) * height / width)
    U, V = np.meshgrid(u, v)
    rot = pose.matrix()[:3, :3]
    d = np.stack([np.ones_like(U), -U, -V], axis=-1).reshape(-1, 3) @ rot.T
    # Distance to the box's faces along each ray: the nearest exit.
    with np.errstate(divide="ignore"):
        t = np.where(d > 0, (ROOM[1] - pose.position) / d, (ROOM[0] - pose.position) / d)
    return pose.position + d * np.nanmin(np.where(t > 0, t, np.inf), axis=1, keepdims=True)


def lab_map() -> VoxelMap:
    m = VoxelMap(0.1, 128, BOUNDS)
    for x, y, yaw in [(0.6, 0.6, 0.8), (1.0, 2.2, 0.0), (0.8, 3.6, -0.7), (1.6, 1.4, 0.3)]:
        pose = Pose([x, y, SENSOR_Z], yaw, PITCH)
        m.integrate(camera_scan(pose), pose.position)
    return m


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=20)
    args = ap.parse_args(argv)
    m = lab_map()
    pose = Pose([1.6, 1.8, SENSOR_Z], 0.4, PITCH)
    r, alpha = 2.0, 0.5
    # The teammates have already taken the best viewpoints, each in turn, so that the
    # robot's own best views overlap theirs and coordination has to search.
    t0 = time.perf_counter()
    mates = [Teammate(select_viewpoint(m, pose, r, alpha, strategy="coordinated").pose, r, alpha)]
    first = time.perf_counter() - t0
    for _ in range(2):
        mates.append(Teammate(select_viewpoint(m, pose, r, alpha, mates, strategy="coordinated").pose, r, alpha))
    print(f"map: {len(m)} observed voxels of {m.grid.n_voxels}, entropy {m.entropy():.0f} bits")
    print(f"first call (compiles, or loads numba's on-disk cache): {first * 1e3:.0f} ms")

    for label, params, strategy in [("coordinated", ExploreParams(), "coordinated"),
                                    ("uncoordinated", ExploreParams(), "uncoordinated"),
                                    ("coordinated, occlusion-aware", ExploreParams(occlusion_aware=True),
                                     "coordinated"),
                                    ("information-rate", ExploreParams(), "information-rate"),
                                    ("information-rate-assigned (a path field per teammate)", ExploreParams(),
                                     "information-rate-assigned")]:
        select_viewpoint(m, pose, r, alpha, mates, params, strategy)     # compile / load the cache
        totals, terms = [], {}
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            ctx = SelectionContext(m, pose, r, alpha, mates, params)
            vp = STRATEGIES[strategy](ctx)
            totals.append(time.perf_counter() - t0)
            for k, v in ctx.timings.items():
                terms.setdefault(k, []).append(v)
        total = np.median(totals) * 1e3
        print(f"\n{label}: {total:.1f} ms per selection (median of {args.repeats}); "
              f"{len(ctx.candidates.index)} candidates, cone of <= {ctx.cone_table().max_length} voxel offsets")
        named = {"entropy": "dense H", "expected_coverage": "dense E[C]", "candidates": "candidates N_Γ (eq. 24)",
                 "gradient": "gradient (eqs. 25-28)", "team_visible": "teammates' W_i (eqs. 15, 18)",
                 "team_bodies": "teammates' bodies O_j", "cone_table": "visible-region table (eq. 12)",
                 "reachability": "ρ (eq. 30)", "planned_ways": "ρ (eq. 30) and ways on planned paths", "cone_sums": "visible maps / MI (eqs. 9, 15) → λ",
                 "interference": "η (eq. 31)"}
        accounted = 0.0
        for k, v in terms.items():
            ms = np.median(v) * 1e3
            accounted += ms
            print(f"  {named.get(k, k):42s} {ms:7.2f} ms")
        print(f"  {'cost, λ, argmax and the rest':42s} {total - accounted:7.2f} ms")
        if vp is not None:
            print(f"  -> x_s = {np.round(vp.position, 2)}, yaw {vp.yaw:+.2f} rad, utility {vp.utility:.4f}, "
                  + ", ".join(f"{k} {v:.3g}" for k, v in vp.terms.items()))

    # The exhaustive cost of the visible maps, for reference: every candidate, no pruning.
    ctx = SelectionContext(m, pose, r, alpha, mates, ExploreParams())
    ctx.cone_sums(ctx.team_weights)
    ts = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        ctx.cone_sums(ctx.team_weights)
        ts.append(time.perf_counter() - t0)
    print(f"\nMI over all {len(ctx.candidates.index)} candidates without pruning: {np.median(ts) * 1e3:.2f} ms")


if __name__ == "__main__":
    main()
