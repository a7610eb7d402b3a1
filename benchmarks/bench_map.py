"""Speed, memory and agreement of entromap's VoxelMap against OctoMap on the same clouds.

Integrates, in one run and at voxel sizes 0.1 m and 0.05 m:

* ``camera`` — one 160 x 120 frame of a pinhole stereo camera (60 deg hfov) in a
  room whose walls and boxes are 0.5-4.5 m away, with stereo-like depth noise
  (sigma_z grows with z^2);
* ``laser`` — three sweeps of a spinning 32-beam scanner (2800 azimuth steps, about
  87,000 returns each, ranges up to 25 m, sigma = 2 cm) from three origins in a
  40 x 30 x 8 m hall with boxes, so updates accumulate;

into ``entromap.VoxelMap`` (in both evidence modes of its sensor model: per-ray,
the default, and per-scan) and ``octomap.OcTree`` (octomap-python, default
parameters: hit 0.7, miss 0.4, clamping 0.12/0.97), and prints per cloud and voxel size:

* integration time: median wall time of building a fresh map from all the cloud's
  scans, over n runs (up to 5, fewer where the runs of one measurement pass 25 s;
  one with ``--quick``), entromap's two modes and OctoMap's runs interleaved, after a
  warm-up that loads or compiles entromap's numba kernels (their on-disk cache makes
  that fast after the first run of a checkout);
* the time ratio entromap / OctoMap for each mode (target <= 0.5);
* memory per observed voxel: entromap ``m.nbytes / len(m)``; OctoMap
  ``memoryUsage() / getNumLeafNodes()`` (per leaf; pruned leaves stand for several
  voxels, so the table also gives OctoMap's bytes per voxel entromap observed);
  target: entromap's at most OctoMap's per leaf;
* classification agreement on the voxels both maps observed: OctoMap is queried at
  entromap's voxel centres (``getLabels``, the vectorised ``search`` +
  ``isNodeOccupied``; checked against them on a sample); entromap's voxel is
  occupied when E[C] > 0.5, free when E[C] < 0.5 and *undecided* when E[C] is 0.5
  up to rounding (equal hit and free counts), which counts as a disagreement.
  Target >= 97 %, for the per-scan map (the default, OctoMap's hit-wins rule); the
  per-ray map's agreement and its disagreements are printed below the table: it
  calls a voxel that more rays cross than end in mostly free, where OctoMap calls
  any voxel a ray ended in occupied. Where a map has more than ``--sample`` free voxels, the free
  ones are sampled (seeded) and the agreement is a stratified estimate; occupied
  and undecided voxels are always all checked.

Run: ``.venv/bin/python benchmarks/bench_map.py [--quick] [--seed N]``.
"""
from __future__ import annotations

import entromap  # noqa: F401  (first: it keeps NumPy to the kernels missions are pinned with)
import argparse
import gc
import os
import platform
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import octomap  # noqa: E402

from clouds import camera_cloud, laser_scans  # noqa: E402
from entromap import VoxelMap  # noqa: E402
from entromap.sensor_model import SensorModel  # noqa: E402

VOXEL_SIZES = (0.1, 0.05)
TIE = 1e-9          # |E[C] - 0.5| below this: undecided (equal evidence either way)
OCC, FREE, UNDECIDED, UNKNOWN = 1, 0, 2, -1


def _timed_pair(fns, reps: int, budget_s: float):
    """Median wall times of each of ``fns``, called in turn (interleaved, so load drifts hit both alike).

    Each function is run at least once and at most ``reps`` times; once its runs
    add up to more than ``budget_s`` seconds it is not repeated. Returns, per
    function, (median s, number of runs, result of the last run).
    """
    times = [[] for _ in fns]
    results = [None] * len(fns)
    while True:
        todo = [i for i, t in enumerate(times) if not t or (len(t) < reps and sum(t) <= budget_s)]
        if not todo:
            break
        for i in todo:
            results[i] = None
            gc.collect()
            gc.disable()
            t0 = time.perf_counter()
            results[i] = fns[i]()
            times[i].append(time.perf_counter() - t0)
            gc.enable()
    return [(float(np.median(t)), len(t), r) for t, r in zip(times, results)]


PER_RAY, PER_SCAN = SensorModel(evidence="per-ray"), SensorModel(evidence="per-scan")


def build_entromap(scans, eps, model):
    m = VoxelMap(voxel_size=eps, model=model)
    for s in scans:
        m.integrate(s.points, s.origin)
    return m


def build_octomap(scans, eps):
    tree = octomap.OcTree(eps)
    for s in scans:
        tree.insertPointCloud(s.points, s.origin)
    return tree


def entromap_classes(m) -> np.ndarray:
    ec = m.observed_coverage()
    cls = np.where(ec > 0.5, OCC, FREE)
    cls[np.abs(ec - 0.5) < TIE] = UNDECIDED
    return cls


def check_labels(tree, centres, rng, n=2000) -> int:
    """Mismatches between ``getLabels`` and per-point ``search`` + ``isNodeOccupied`` on a sample."""
    pick = centres[rng.choice(len(centres), size=min(n, len(centres)), replace=False)]
    fast = tree.getLabels(pick)
    bad = 0
    for p, lab in zip(pick, fast):
        node = tree.search(p)
        try:
            slow = int(tree.isNodeOccupied(node))
        except octomap.NullPointerException:
            slow = UNKNOWN
        bad += slow != lab
    return bad


def agreement(m, tree, rng, sample: int):
    """Agreement of the two classifications on voxels both observed (stratified over entromap's classes).

    Returns a dict with the estimated number of voxels both observed, the agreement,
    the shares of the disagreement kinds, and the agreement on surface voxels
    (those at least one map calls occupied).
    """
    idx = m.observed_indices()
    cls = entromap_classes(m)
    centres = m.grid.centre(idx)
    strata = []                               # (entromap class array, octomap labels, weight)
    for c in (OCC, UNDECIDED, FREE):
        sel = np.flatnonzero(cls == c)
        w = 1.0
        if c == FREE and len(sel) > sample:
            w = len(sel) / sample
            sel = np.sort(rng.choice(sel, size=sample, replace=False))
        strata.append((cls[sel], tree.getLabels(centres[sel]), w))
    tally = {}
    for ec, ol, w in strata:
        both = ol != UNKNOWN
        for key, mask in {
            "both": both,
            "agree": both & (((ec == OCC) & (ol == 1)) | ((ec == FREE) & (ol == 0))),
            "e_occ_o_free": both & (ec == OCC) & (ol == 0),
            "e_free_o_occ": both & (ec == FREE) & (ol == 1),
            "e_tie": both & (ec == UNDECIDED),
            "surface": both & ((ec == OCC) | (ol == 1)),
            "surface_agree": both & (ec == OCC) & (ol == 1),
            "e_only": ~both,
        }.items():
            tally[key] = tally.get(key, 0.0) + w * np.count_nonzero(mask)
    both = max(tally["both"], 1.0)
    return {
        "both": tally["both"],
        "e_only": tally["e_only"],
        "agree": tally["agree"] / both,
        "e_occ_o_free": tally["e_occ_o_free"] / both,
        "e_free_o_occ": tally["e_free_o_occ"] / both,
        "e_tie": tally["e_tie"] / both,
        "surface": tally["surface"],
        "surface_agree": tally["surface_agree"] / max(tally["surface"], 1.0),
        "sampled": any(w != 1.0 for _, _, w in strata),
        "label_check": check_labels(tree, centres, rng),
    }


def _measure(clouds, reps: int, budget: float, rng, sample: int) -> list[dict]:
    """Build each cloud's maps at each voxel size (entromap per ray and per scan, OctoMap): times and agreement."""
    rows = []
    for name, scans in clouds.items():
        for eps in VOXEL_SIZES:
            (te, ne, m), (ts, ns, m_scan), (to, no, tree) = _timed_pair(
                [lambda: build_entromap(scans, eps, PER_RAY), lambda: build_entromap(scans, eps, PER_SCAN),
                 lambda: build_octomap(scans, eps)], reps, budget)
            ag = agreement(m, tree, rng, sample)
            ag_scan = agreement(m_scan, tree, rng, sample)
            rows.append(dict(cloud=name, eps=eps, points=sum(len(s.points) for s in scans), voxels=len(m),
                             te=te, ne=ne, ts=ts, ns=ns, to=to, no=no, e_b=m.nbytes / len(m),
                             o_b=tree.memoryUsage() / tree.getNumLeafNodes(), o_leaves=tree.getNumLeafNodes(),
                             o_bv=tree.memoryUsage() / len(m), agree_ray=ag["agree"],
                             surface_agree_ray=ag["surface_agree"], tie_ray=ag["e_tie"],
                             **{k: v for k, v in ag.items() if k.startswith("e_") and k != "e_only"},
                             **{k: v for k, v in ag_scan.items() if not k.startswith("e_") or k == "e_only"}))
            del m, m_scan, tree
            gc.collect()
    return rows


def _report(rows: list[dict]) -> None:
    """Print the table of :func:`_measure`'s rows, the agreement and disagreement lines and the targets."""
    hdr = (f"{'cloud':<7}{'eps m':>6}{'points':>8}{'voxels':>10}{'per-ray s':>12}{'per-scan s':>12}"
           f"{'OctoMap s':>11}{'ratio ray':>10}{'ratio scan':>11}"
           f"{'B/vox E':>9}{'B/leaf O':>10}{'B/vox O':>9}{'both obs':>10}{'agree %':>9}{'surf %':>8}")
    print(hdr)
    print("-" * len(hdr))
    for r in rows:
        print(f"{r['cloud']:<7}{r['eps']:>6.2f}{r['points']:>8}{r['voxels']:>10}"
              f"{r['te']:>8.3f} ({r['ne']}){r['ts']:>8.3f} ({r['ns']}){r['to']:>7.3f} ({r['no']})"
              f"{r['te'] / r['to']:>10.2f}{r['ts'] / r['to']:>11.2f}"
              f"{r['e_b']:>9.1f}{r['o_b']:>10.1f}{r['o_bv']:>9.1f}{r['both']:>10.0f}{100 * r['agree']:>9.2f}"
              f"{100 * r['surface_agree']:>8.1f}")
    print()
    print("agree % and surf % above: the per-scan map. Per-ray map against OctoMap: agreement %, "
          "on surface voxels %, undecided (E[C]=0.5) %")
    for r in rows:
        print(f"  {r['cloud']:<7}{r['eps']:.2f}: {100 * r['agree_ray']:6.2f} {100 * r['surface_agree_ray']:6.1f} "
              f"{100 * r['tie_ray']:6.2f}")
    print()
    print("per-ray disagreements, % of voxels both observed: E occ/O free, E free/O occ, E undecided (E[C]=0.5)")
    for r in rows:
        print(f"  {r['cloud']:<7}{r['eps']:.2f}: {100 * r['e_occ_o_free']:6.2f} {100 * r['e_free_o_occ']:6.2f} "
              f"{100 * r['e_tie']:6.2f}   entromap-only voxels {r['e_only']:.0f}, OctoMap leaves {r['o_leaves']}"
              f"{', free voxels sampled' if r['sampled'] else ''}; getLabels vs search mismatches {r['label_check']}")
    print()
    ok_t = all(max(r["te"], r["ts"]) / r["to"] <= 0.5 for r in rows)
    ok_m = all(r["e_b"] <= r["o_b"] for r in rows)
    ok_a = all(r["agree"] >= 0.97 for r in rows)
    print(f"targets: time ratio <= 0.5 (both modes) {'met' if ok_t else 'MISSED'}; memory per voxel <= OctoMap's "
          f"{'met' if ok_m else 'MISSED'}; agreement >= 97 % {'met' if ok_a else 'MISSED'}")
    print("columns: times are medians over (n) runs, each building a fresh map from all scans; B/vox E = "
          "m.nbytes/len(m); B/leaf O = memoryUsage()/getNumLeafNodes(); B/vox O = memoryUsage()/len(entromap); "
          "surf % = agreement on voxels either map calls occupied")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="one timed repetition per measurement")
    ap.add_argument("--seed", type=int, default=0, help="seed of the numpy Generator for the clouds (default 0)")
    ap.add_argument("--sample", type=int, default=1_000_000,
                    help="free voxels checked per map for the agreement before sampling (default 1e6)")
    args = ap.parse_args(argv)
    reps = 1 if args.quick else 5
    budget = 0.0 if args.quick else 25.0      # s of runs per measurement, past which no more are added

    t_start = time.perf_counter()
    rng = np.random.default_rng(args.seed)
    cam = camera_cloud(rng)
    clouds = {"camera": [cam], "laser": laser_scans(rng)}

    # Warm-up: the first integrate of a process loads (or, in a fresh checkout, compiles) numba kernels.
    t0 = time.perf_counter()
    warm = VoxelMap(voxel_size=0.1)
    warm.integrate(cam.points[:500], cam.origin)
    warm.observed_coverage()
    t_warm = time.perf_counter() - t0

    print(f"entromap vs OctoMap  (seed {args.seed}, {'quick' if args.quick else 'full'} run; "
          f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores; both single-threaded)")
    print(f"warm-up (numba kernels load/compile, untimed below): {t_warm:.2f} s")
    for name, scans in clouds.items():
        n = sum(len(s.points) for s in scans)
        r = np.concatenate([np.linalg.norm(s.points - s.origin, axis=1) for s in scans])
        print(f"cloud {name}: {len(scans)} scan(s), {n} points, range {r.min():.2f}-{r.max():.2f} m")
    print()

    rows = _measure(clouds, reps, budget, rng, args.sample)
    _report(rows)
    print(f"total run time {time.perf_counter() - t_start:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
