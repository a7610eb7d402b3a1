"""The map's evidence modes on the default stereo mission, against the paper's entropy curve.

Runs the default mission (the lab, 2 robots, the default strategy, stereo) for several
seeds with each evidence mode of the sensor model (``per-ray``, ``per-scan``),
to ``--max-time`` (default 5 844 s, the paper's Fig. 6 mission) with a stop
fraction low enough never to stop it early.

Each mode runs with the cost sensitivity κ derived for it (``ExploreParams.kappa``:
0.025 per-ray, 0.005 per-scan; ``--kappa`` sets one for both). It prints:

* the team map's normalised entropy H/H0 at the paper's instants (149, 521,
  885, 1 149 and 5 844 s; the value at t is the last one reached by then, so a
  mission whose robots have all finished keeps its final value), mean ± standard
  deviation over seeds, beside the paper's 0.886, 0.644, 0.589, 0.489, 0.240;
* how the missions ended (mean simulated end time, stop reasons);
* accuracy of the final team maps (``MapScorer``: coverage error |E[C] − c| of
  observed surface and free voxels, calibration error, occupied precision and
  recall within one voxel and strict), and the calibration table pooled over seeds.

Run: ``.venv/bin/python benchmarks/bench_evidence.py [--seeds 5] [--workers 2] [--quick]
[--count-cap N] [--out benchmarks/results/evidence.csv]`` (``--quick``: 2 seeds). Missions run in a
process pool of at most 2 workers. With ``--out`` a row per mission goes to the CSV (rows already there
are kept and not run again) for the results page, whose table is :func:`table`.
"""
from __future__ import annotations

import entromap  # noqa: F401  (first: it keeps NumPy to the kernels missions are pinned with)
import argparse
import csv
import json
import os
import sys
import time
from collections import Counter
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from entromap.cores import shared_among  # noqa: E402
from entromap.explore import ExploreParams  # noqa: E402
from entromap.explore.registry import DEFAULT_STRATEGY  # noqa: E402
from entromap.sensor_model import EVIDENCE_MODES, SensorModel  # noqa: E402
from labsim.mission.config import MissionConfig  # noqa: E402
from labsim.mission.runner import MissionRunner  # noqa: E402
from labsim.provenance import package_versions, source_commit  # noqa: E402

PAPER_TIMES_S = (149.0, 521.0, 885.0, 1149.0, 5844.0)
PAPER_FRACTIONS = (0.886, 0.644, 0.589, 0.489, 0.240)
"""The paper's Fig. 6 mission: 114 674 / 83 307 / 76 167 / 63 299 / 31 000 of 129 360 bits."""
MAX_WORKERS = 2
COLUMNS = ("mode", "count_cap", "kappa", "information_min_share", "refine_near", "seed", "max_time_s",
           *(f"h_{t:.0f}" for t in PAPER_TIMES_S),
           "end_s", "stop_reason", "unobserved_share", "commit", "versions")
KAPPA_FOR_MODE = {"per-ray": 0.025, "per-scan": 0.005}
"""κ (eq. 33) as ``ExploreParams.kappa``'s docstring derives it for each mode's per-scan information;
each mode runs with its own (``--kappa`` overrides both)."""


def entropy_at(rows, initial: float, times) -> list[float]:
    """H/H0 of the team map at each time: the last entropy row at or before it."""
    t = np.array([r[0] for r in rows])
    h = np.array([r[1] for r in rows])
    return [float(h[np.searchsorted(t, when, side="right") - 1] / initial) for when in times]


def run_one(job) -> dict:
    mode, seed, max_time, fraction, kappa, count_cap, floor, refine = job
    model = SensorModel(evidence=mode, **({} if count_cap is None else {"count_cap": count_cap}))
    cfg = MissionConfig(world="lab", robots=2, sensor="stereo", seed=seed, max_time_s=max_time,
                        stop_entropy_fraction=fraction, sensor_model=model,
                        explore=ExploreParams(kappa=KAPPA_FOR_MODE[mode] if kappa is None else kappa,
                                              information_min_share=floor, refine_near=refine))
    t0 = time.perf_counter()
    result = MissionRunner(cfg).run()
    s = result.summary
    return {"mode": mode, "seed": seed, "count_cap": model.count_cap, "kappa": cfg.explore.kappa, "floor": floor, "refine_near": refine,
            "wall_s": time.perf_counter() - t0,
            "fractions": entropy_at(result.entropy_rows, s["initial_entropy_bits"], PAPER_TIMES_S),
            "final_fraction": s["final_entropy_fraction"], "mission_time_s": s["mission_time_s"], "stop_reason": s["stop_reason"], "accuracy": s["accuracy"]}


def csv_row(run: dict, max_time: float, commit: str | None) -> dict:
    """A mission's line of the results CSV (:data:`COLUMNS`)."""
    return {"mode": run["mode"], "count_cap": run["count_cap"], "kappa": run["kappa"],
            "information_min_share": run["floor"], "refine_near": run["refine_near"], "seed": run["seed"],
            "max_time_s": max_time, **{f"h_{t:.0f}": f"{f:.4f}" for t, f in zip(PAPER_TIMES_S, run["fractions"])},
            "end_s": f"{run['mission_time_s']:.1f}", "stop_reason": run["stop_reason"],
            "unobserved_share": f"{1.0 - run['accuracy']['observed_share']:.4f}", "commit": commit or "",
            "versions": json.dumps(package_versions(), sort_keys=True)}


def table(rows: list[dict]) -> str:
    """The team map's H/H0 at the paper's Fig. 6 instants, mean ± sd over seeds, a line per evidence mode,
    count cap, κ, information floor (``ExploreParams.information_min_share``) and ``refine_near``, under the
    paper's own line."""
    head = ("| evidence | count cap | κ | information floor | near refinement | seeds | "
            + " | ".join(f"t = {t:.0f} s" for t in PAPER_TIMES_S) + " |\n|---|---|---|---|---|---|"
            + "---|" * len(PAPER_TIMES_S) + "\n")
    lines = ["| the paper (Fig. 6) | | | | | | " + " | ".join(f"{f:.3f}" for f in PAPER_FRACTIONS) + " |"]

    def cell(r):
        return (r["mode"], int(r["count_cap"]), float(r["kappa"]), float(r["information_min_share"]),
                r["refine_near"] == "True")
    for key in sorted({cell(r) for r in rows}, key=lambda k: (k[0], k[1], k[2], k[4], -k[3])):
        here = [r for r in rows if cell(r) == key]
        cells = [_mean_sd(float(r[f"h_{t:.0f}"]) for r in here) for t in PAPER_TIMES_S]
        lines.append(f"| {key[0]} | {key[1]} | {key[2]:g} | {key[3]:g} | {'on' if key[4] else 'off'} | {len(here)} | "
                     + " | ".join(cells) + " |")
    return head + "\n".join(lines) + "\n"


def _mean_sd(values) -> str:
    v = np.array([x for x in values if x is not None], dtype=float)
    if len(v) == 0:
        return "—"
    return f"{v.mean():.3f} ± {v.std(ddof=1):.3f}" if len(v) > 1 else f"{v[0]:.3f}"


def report(runs: list[dict], modes) -> None:
    print("H/H0 of the team map (mean ± sd over seeds)")
    print(f"{'mode':<10}" + "".join(f"{f't={t:.0f} s':>18}" for t in PAPER_TIMES_S))
    print(f"{'paper':<10}" + "".join(f"{f:>18.3f}" for f in PAPER_FRACTIONS))
    for mode in modes:
        rs = [r for r in runs if r["mode"] == mode]
        print(f"{mode:<10}" + "".join(f"{_mean_sd(r['fractions'][k] for r in rs):>18}"
                                       for k in range(len(PAPER_TIMES_S))))
    print()
    print("missions: mean end (simulated s), stop reasons, mean wall s; the final H/H0 held by voxels never "
          "observed (7 bits each: 1 - observed share) and by the observed ones")
    for mode in modes:
        rs = [r for r in runs if r["mode"] == mode]
        reasons = Counter(r["stop_reason"] for r in rs)
        unobserved = [1.0 - r["accuracy"]["observed_share"] for r in rs]
        print(f"  {mode:<10}{np.mean([r['mission_time_s'] for r in rs]):8.0f}  {dict(reasons)}  "
              f"{np.mean([r['wall_s'] for r in rs]):6.0f}   unobserved {_mean_sd(unobserved)}, observed "
              f"{_mean_sd(r['final_fraction'] - u for r, u in zip(rs, unobserved))}")
    print()
    keys = [("coverage MAE all", lambda a: a["coverage_mae"]["all"]),
            ("surface", lambda a: a["coverage_mae"]["surface"]),
            ("free", lambda a: a["coverage_mae"]["free"]),
            ("calib. err", lambda a: a["calibration_error"]),
            ("occ prec", lambda a: a["occupied_precision"]),
            ("occ rec", lambda a: a["occupied_recall"]),
            ("prec strict", lambda a: a["occupied_precision_strict"]),
            ("rec strict", lambda a: a["occupied_recall_strict"]),
            ("free obs", lambda a: a["observed_free_share"])]
    print("accuracy of the final team map (boundary layer excluded; mean ± sd over seeds)")
    print(f"{'mode':<10}" + "".join(f"{k:>18}" for k, _ in keys))
    for mode in modes:
        rs = [r for r in runs if r["mode"] == mode]
        print(f"{mode:<10}" + "".join(f"{_mean_sd(get(r['accuracy']) for r in rs):>18}" for _, get in keys))
    print()
    print("calibration, pooled over seeds: E[C] bin, voxels, mean E[C], mean true coverage")
    for mode in modes:
        rs = [r for r in runs if r["mode"] == mode]
        print(f"  {mode}")
        for b in range(len(rs[0]["accuracy"]["calibration"])):
            bins = [r["accuracy"]["calibration"][b] for r in rs]
            n = sum(x["voxels"] for x in bins)
            if not n:
                continue
            e = sum(x["voxels"] * x["mean_expected"] for x in bins if x["voxels"]) / n
            c = sum(x["voxels"] * x["mean_true"] for x in bins if x["voxels"]) / n
            print(f"    [{bins[0]['lo']:.1f}, {bins[0]['hi']:.1f})  {n:7d}  {e:.3f}  {c:.3f}")


def parser() -> argparse.ArgumentParser:
    """The command line: the missions to run and where their rows go."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, default=5, help="seeds 0..N-1 per mode (default 5)")
    ap.add_argument("--quick", action="store_true", help="2 seeds")
    ap.add_argument("--workers", type=int, default=MAX_WORKERS, help=f"processes, at most {MAX_WORKERS}")
    ap.add_argument("--max-time", type=float, default=PAPER_TIMES_S[-1], help="simulated limit, s (default 5844)")
    ap.add_argument("--fraction", type=float, default=0.05,
                    help="stop entropy fraction, low enough not to stop early (default 0.05)")
    ap.add_argument("--modes", default=",".join(EVIDENCE_MODES), help="evidence modes, comma-separated")
    ap.add_argument("--kappa", type=float, default=None,
                    help="κ for every mode instead of each mode's derived one (0.025 per-ray, 0.005 per-scan)")
    ap.add_argument("--count-cap", type=int, default=None,
                    help=f"SensorModel.count_cap (default {SensorModel().count_cap})")
    ap.add_argument("--information-min-share", type=float, default=ExploreParams().information_min_share,
                    help="ExploreParams.information_min_share: the least share of a cone's expected entropy drop "
                         f"a view must show (default {ExploreParams().information_min_share})")
    ap.add_argument("--refine-near", action=argparse.BooleanOptionalAction, default=ExploreParams().refine_near,
                    help="ExploreParams.refine_near: refine near views before eq. (33) (default: on)")
    ap.add_argument("--out", type=Path, default=None, help="results CSV to add a row per mission to")
    return ap


def main(argv=None) -> int:
    ap = parser()
    args = ap.parse_args(argv)
    modes = [m.strip() for m in args.modes.split(",") if m.strip()]
    bad = [m for m in modes if m not in EVIDENCE_MODES]
    if bad or not modes:
        ap.error(f"--modes: unknown {bad}; known: {', '.join(EVIDENCE_MODES)}")
    if not 1 <= args.workers <= MAX_WORKERS:
        ap.error(f"--workers must be 1..{MAX_WORKERS}")
    seeds = range(2 if args.quick else args.seeds)
    try:
        cap = SensorModel(count_cap=SensorModel().count_cap if args.count_cap is None else args.count_cap).count_cap
    except ValueError as exc:
        ap.error(f"--count-cap: {exc}")
    try:
        floor = ExploreParams(information_min_share=args.information_min_share).information_min_share
    except ValueError as exc:
        ap.error(f"--information-min-share: {exc}")
    kept = list(csv.DictReader(open(args.out, newline=""))) if args.out and args.out.exists() else []
    done = {(r["mode"], int(r["count_cap"]), float(r["kappa"]), float(r["information_min_share"]),
             r["refine_near"] == "True", int(r["seed"]), float(r["max_time_s"])) for r in kept}
    jobs = [(mode, seed, args.max_time, args.fraction, args.kappa, cap, floor, args.refine_near)
            for seed in seeds for mode in modes
            if (mode, cap, KAPPA_FOR_MODE[mode] if args.kappa is None else args.kappa, floor, args.refine_near, seed,
                args.max_time) not in done]
    t0 = time.perf_counter()
    kappas = {m: KAPPA_FOR_MODE[m] if args.kappa is None else args.kappa for m in modes}
    print(f"{len(jobs)} missions: lab, 2 robots, {DEFAULT_STRATEGY}, stereo, seeds {list(seeds)}, to {args.max_time:g} s "
          f"(stop at H = {args.fraction:g} H0), kappa {kappas}, {args.workers} worker(s)", flush=True)
    runs = []
    commit = source_commit()
    with ProcessPoolExecutor(args.workers, **shared_among(args.workers)) as pool:
        for r in pool.map(run_one, jobs):
            runs.append(r)
            if args.out:
                append_row(args.out, csv_row(r, args.max_time, commit))
            print(f"  {r['mode']:<9} seed {r['seed']}: H/H0 {' '.join(f'{f:.3f}' for f in r['fractions'])}, "
                  f"ended {r['mission_time_s']:.0f} s ({r['stop_reason']}), {r['wall_s']:.0f} s wall", flush=True)
    if runs:
        report(runs, sorted({r["mode"] for r in runs}, key=modes.index))
    if args.out:
        print(table(list(csv.DictReader(open(args.out, newline="")))))
    print(f"\ntotal wall time {time.perf_counter() - t0:.0f} s")
    return 0


def append_row(path: Path, row: dict) -> None:
    """Add ``row`` to the results CSV at ``path``, with the header when the file is new."""
    path.parent.mkdir(parents=True, exist_ok=True)
    new = not path.exists()
    with open(path, "a", newline="") as fh:
        writer = csv.DictWriter(fh, COLUMNS)
        if new:
            writer.writeheader()
        writer.writerow(row)


if __name__ == "__main__":
    sys.exit(main())
