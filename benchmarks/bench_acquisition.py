"""Time one sensor acquisition at 160x120 in a shipped world: stereo, split per stage, and ray cast.

Robot 0 of a two-robot team turns on the spot through a ring of headings; each
run acquires from the next heading. Stereo stages: render both images
(TinyRenderer), match (two SGBM passes and the left-right check), back-project
(depth range and pinhole), filter (Open3D statistical outlier removal), and
``total``, the whole acquisition timed end to end. The stereo cloud is also
scored against the ray-cast depth (points within 2 m). Figures are medians
over ``--runs`` runs after ``--warmup`` runs.

Run: ``.venv/bin/python benchmarks/bench_acquisition.py [--runs 50] [--world lab]``
"""
from __future__ import annotations

import entromap  # noqa: F401  (first: it keeps NumPy to the kernels missions are pinned with)
import argparse
import dataclasses
import pathlib
import sys
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

from labsim.rangecam import RangeCamera, RangeNoise  # noqa: E402
from labsim.sim import Simulation  # noqa: E402
from labsim.world import load_world  # noqa: E402


def timed(fn, *args):
    t0 = time.perf_counter()
    out = fn(*args)
    return out, 1e3 * (time.perf_counter() - t0)


def score(rig, pts_optical, truth):
    """Median |depth error| (m) and share off by > 10 cm, over points whose true depth is under 2 m."""
    u = np.rint(pts_optical[:, 0] / pts_optical[:, 2] * rig.fx + rig.cx).astype(int)
    v = np.rint(pts_optical[:, 1] / pts_optical[:, 2] * rig.fx + rig.cy).astype(int)
    z = truth[v, u]
    err = np.abs(pts_optical[:, 2] - z)[z < 2.0]
    return float(np.median(err)), float(np.mean(err > 0.10))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=50)
    ap.add_argument("--warmup", type=int, default=5)
    ap.add_argument("--world", default="lab")
    args = ap.parse_args(argv)

    with Simulation(load_world(args.world), n_robots=2) as sim:
        robot = sim.robots[0]
        x, y, yaw0 = robot.base_pose()
        cam = robot.stereo_camera
        rig = cam.rig
        unfiltered = dataclasses.replace(rig, outlier_neighbors=0)
        rng = np.random.default_rng(0)
        noise = RangeNoise.stereo_like(rig.fx, rig.baseline, sigma_disparity_px=0.25)
        ranges = {stride: RangeCamera(sim.client, rig.width, rig.height, cam.hfov_deg, rig.max_depth, noise, stride)
                  for stride in (1, 2)}
        truth_cam = RangeCamera(sim.client, rig.width, rig.height, cam.hfov_deg, max_range=8.0)

        rows = {k: [] for k in ("render", "match", "back-project", "filter", "total", "ray 1", "ray 2")}
        counts, quality = [], []
        headings = yaw0 + np.linspace(0, 2 * np.pi, 12, endpoint=False)
        for run in range(args.warmup + args.runs):
            robot.set_base_pose(x, y, headings[run % len(headings)])
            T = robot.T_world_optical()
            (left, right), t_render = timed(cam.capture, T)
            disp, t_match = timed(rig.disparity, left, right)
            raw, t_back = timed(unfiltered.points, disp)
            pts, t_filter = timed(rig.remove_outliers, raw)

            def acquisition():
                return rig.points(rig.disparity(*cam.capture(T)), T)
            world_pts, t_total = timed(acquisition)
            _, t_ray1 = timed(ranges[1].scan, T, rng)
            _, t_ray2 = timed(ranges[2].scan, T, rng)
            if run < args.warmup:
                continue
            for key, val in zip(rows, (t_render, t_match, t_back, t_filter, t_total, t_ray1, t_ray2)):
                rows[key].append(val)
            counts.append((len(raw), len(world_pts)))
            quality.append(score(rig, pts, truth_cam.depth(T)))

    print(f"world {args.world!r}, {rig.width}x{rig.height}, {args.runs} runs after {args.warmup} warm-up, "
          f"median [min, max] ms")
    labels = {"render": "stereo: render both images", "match": "stereo: SGBM x2 + left-right check",
              "back-project": "stereo: depth + back-projection", "filter": "stereo: outlier removal (Open3D)",
              "total": "stereo: whole acquisition", "ray 1": "ray cast, every pixel",
              "ray 2": "ray cast, stride 2"}
    for key, label in labels.items():
        t = np.array(rows[key])
        print(f"  {label:<36s} {np.median(t):7.1f}   [{t.min():6.1f}, {t.max():6.1f}]")
    counts, quality = np.array(counts), np.array(quality)
    print(f"  stereo points per acquisition: {np.median(counts[:, 0]):.0f} before the filter, "
          f"{np.median(counts[:, 1]):.0f} after")
    print(f"  stereo vs ray cast within 2 m: median |depth error| {100 * np.median(quality[:, 0]):.1f} cm, "
          f"share > 10 cm {100 * np.median(quality[:, 1]):.1f} % (medians over runs)")


if __name__ == "__main__":
    main()
