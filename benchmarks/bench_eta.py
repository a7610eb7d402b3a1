"""The mission progress's ETA against the time the mission actually took.

Runs the default mission (``entromap mission``, no options: lab, 2 robots, stereo, seed 0) with the
command line's own progress (:class:`cli.progress.MissionProgress`, quiet) recording its
``(wall s, completion)`` samples, writes the mission's outputs to ``--out``, then asks each
estimator, at 25 %, 50 % and 75 % of the mission's wall time (from its first cycle's end, where the
bar starts), how long is left, against how long was left:

* ``eta_s`` — :func:`cli.progress.eta_s`, the bar's (a decline curve);
* ``mean_pace_eta_s`` — the pace since the start;
* ``last_third_pace_eta_s`` — the pace of the last third of the elapsed time.

Writes ``benchmarks/results/eta.csv`` and its ``eta.meta.json`` sidecar (command, commit,
versions), and the samples as ``--out``/progress_samples.csv.

Run: ``.venv/bin/python benchmarks/bench_eta.py [--out /tmp/ux-main]``.
"""
from __future__ import annotations

import argparse
import csv
import json
import os
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from cli.progress import MissionProgress, eta_s  # noqa: E402
from labsim.mission.config import MissionConfig  # noqa: E402
from labsim.mission.outputs import write_outputs  # noqa: E402
from labsim.mission.runner import MissionRunner  # noqa: E402
from labsim.provenance import package_versions, source_commit  # noqa: E402

SHARES = (0.25, 0.5, 0.75)
RESULTS = ROOT / "benchmarks" / "results"


def mean_pace_eta(samples) -> float | None:
    (start, _), (now, done) = samples[0], samples[-1]
    return (1 - done) * (now - start) / done if done > 0 else None


def last_third_pace_eta(samples) -> float | None:
    (start, _), (now, done) = samples[0], samples[-1]
    then, before = next((w, d) for w, d in samples if w >= now - (now - start) / 3)
    return (1 - done) * (now - then) / (done - before) if done > before else None


def rows_of(samples) -> list[dict]:
    """One row per share of the mission's wall time: each estimator's ETA and the time actually left."""
    start, end = samples[0][0], samples[-1][0]
    rows = []
    for share in SHARES:
        so_far = [s for s in samples if s[0] <= start + share * (end - start)]
        now, done = so_far[-1]
        row = {"share_of_wall": share, "elapsed_s": round(now - start, 2), "completion": round(done, 4),
               "remaining_s": round(end - now, 2)}
        for name, fn in (("eta_s", eta_s), ("mean_pace_eta_s", mean_pace_eta),
                         ("last_third_pace_eta_s", last_third_pace_eta)):
            value = fn(so_far)
            row[name] = "" if value is None else round(value, 2)
        rows.append(row)
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, help="Where the mission's outputs go.  [default: a temporary folder]")
    args = ap.parse_args()
    out = args.out or Path(tempfile.mkdtemp(prefix="bench-eta-"))
    out.mkdir(parents=True, exist_ok=True)
    cfg = MissionConfig()
    progress = MissionProgress(quiet=True)
    with progress:
        progress.aim(cfg.stop_entropy_fraction, cfg.max_time_s)
        runner = MissionRunner(cfg, out_dir=out)
        runner.progress, runner.on_loaded = progress, progress.on_loaded
        result = runner.run()
        write_outputs(result, out, runner.spec.bounds)
    samples = progress.samples
    with open(out / "progress_samples.csv", "w", newline="") as fh:
        csv.writer(fh).writerows([("wall_s", "completion"), *samples])
    rows = rows_of(samples)
    RESULTS.mkdir(exist_ok=True)
    with open(RESULTS / "eta.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    s = result.summary
    commit = source_commit()
    meta = {"title": "Progress: the ETA against the time left",
            "command": ".venv/bin/python benchmarks/bench_eta.py", "commit": commit,
            "versions": package_versions(),
            "notes": (f"The default mission (lab, 2 robots, stereo, seed 0): {s['stop_reason']} at "
                      f"{s['mission_time_s']:.0f} s simulated, {samples[-1][0] - samples[0][0]:.0f} s of wall "
                      f"time from its first cycle's end (load average {os.getloadavg()[0]:.1f} on "
                      f"{os.cpu_count()} CPUs). "
                      "`eta_s` is the bar's (`cli.progress.eta_s`, a decline curve); the two paces are "
                      "the linear estimates it replaced.")}
    (RESULTS / "eta.meta.json").write_text(json.dumps(meta, indent=2) + "\n")
    print(f"{'share':>6} {'elapsed s':>10} {'left s':>8} {'eta_s':>8} {'mean pace':>10} {'last third':>11}")
    for r in rows:
        print(f"{r['share_of_wall']:>6} {r['elapsed_s']:>10} {r['remaining_s']:>8} {r['eta_s']:>8} "
              f"{r['mean_pace_eta_s']:>10} {r['last_third_pace_eta_s']:>11}")


if __name__ == "__main__":
    main()
