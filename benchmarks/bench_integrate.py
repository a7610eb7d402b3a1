"""`entromap integrate` on a public-size laser scan, beside OctoMap on the same data.

Three sweeps of a spinning 32-beam scanner in a 40 x 30 x 8 m hall (``clouds.laser_scans``:
about 87,000 returns each, ranges up to 25 m) are written the two ways ``integrate`` reads:

* an OctoMap scan-graph text file (``NODE x y z roll pitch yaw`` and the points in the sensor frame),
* one binary PLY per sweep (Open3D) with a CSV manifest of the poses,

and each is integrated by the command line in a fresh process (its own report of time, bytes per
voxel and peak memory is printed), then in this process by the library, timing reading and
integration apart. OctoMap (octomap-python, default parameters) integrates the same world-frame
points with ``insertPointCloud`` (what ``graph2tree`` does); its bytes per leaf are
``memoryUsage() / getNumLeafNodes()``.

Run: ``.venv/bin/python benchmarks/bench_integrate.py [--voxel-size 0.1] [--sweeps 3]``.
"""
from __future__ import annotations

import entromap  # noqa: F401  (first: it keeps NumPy to the kernels missions are pinned with)
import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import open3d as o3d

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

import octomap  # noqa: E402

from clouds import laser_scans  # noqa: E402
from entromap import VoxelMap  # noqa: E402
from entromap.io.clouds import integrate_scans, scan_sources  # noqa: E402


def write_inputs(scans, d: Path) -> tuple[Path, Path]:
    graph = d / "hall.graph.txt"
    with open(graph, "w") as fh:
        for s in scans:
            fh.write("NODE {:.6f} {:.6f} {:.6f} 0 0 0\n".format(*s.origin))
            np.savetxt(fh, s.points - s.origin, fmt="%.5f")
    rows = ["file,x,y,z,roll,pitch,yaw"]
    for k, s in enumerate(scans):
        pc = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(s.points - s.origin))
        o3d.io.write_point_cloud(str(d / f"sweep{k}.ply"), pc)
        rows.append(f"sweep{k}.ply,{s.origin[0]},{s.origin[1]},{s.origin[2]},0,0,0")
    manifest = d / "hall.csv"
    manifest.write_text("\n".join(rows) + "\n")
    return graph, manifest


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--voxel-size", type=float, default=0.1)
    ap.add_argument("--sweeps", type=int, default=3, choices=(1, 2, 3))
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    eps = args.voxel_size
    scans = laser_scans(np.random.default_rng(args.seed))[: args.sweeps]
    n = sum(len(s.points) for s in scans)
    ranges = np.concatenate([np.linalg.norm(s.points - s.origin, axis=1) for s in scans])
    print(f"{len(scans)} sweeps, {n} points, ranges {ranges.min():.1f}-{ranges.max():.1f} m, voxel {eps} m "
          f"(machine: {os.cpu_count()} cores, shared)")
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        inputs = write_inputs(scans, d)
        VoxelMap(eps).integrate(scans[0].points[:100], scans[0].origin)   # load the numba kernels
        for src in inputs:
            cmd = [str(Path(sys.executable).parent / "entromap"), "integrate", str(src), "--out", str(d / "map.npz"),
                   "--voxel-size", str(eps), "--quiet"]
            t0 = time.perf_counter()
            out = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, check=True).stdout.strip()
            print(f"\nentromap integrate {src.name} (fresh process, {time.perf_counter() - t0:.2f} s with start-up):"
                  f"\n  {out}")
            t0 = time.perf_counter()
            sources = scan_sources(src)
            loaded = [s.load() for s in sources]
            t_read = time.perf_counter() - t0
            m = VoxelMap(eps)
            t0 = time.perf_counter()
            integrate_scans(m, [type(s)(s.label, lambda p=p: p) for s, p in zip(sources, loaded)])
            t_int = time.perf_counter() - t0
            print(f"  in process: read {t_read:.2f} s, integrate {t_int:.2f} s, {len(m)} voxels, "
                  f"{m.nbytes / len(m):.1f} bytes/voxel")
        tree = octomap.OcTree(eps)
        t0 = time.perf_counter()
        for s in scans:
            tree.insertPointCloud(s.points, s.origin)
        t_oct = time.perf_counter() - t0
        leaves = tree.getNumLeafNodes()
        print(f"\nOctoMap insertPointCloud: {t_oct:.2f} s, {leaves} leaves, {tree.memoryUsage() / leaves:.1f} bytes/leaf, "
              f"{tree.memoryUsage() / len(m):.1f} bytes per voxel entromap observed")
        print(f"entromap integration / OctoMap: {t_int / t_oct:.2f}")


if __name__ == "__main__":
    main()
