"""Statistics, tables and plots of a sweep's records."""
from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy import stats  # noqa: E402

from entromap.bus import message_rate  # noqa: E402
from entromap.io.atomic import atomic_path  # noqa: E402

PAPER_TEAM_PERCENT = {"coordinated": 62.4, "uncoordinated": 72.1}
"""Two-robot mission time as % of one robot's, §VI-A of the paper."""


def flatten(record: dict, fractions) -> dict:
    """One CSV row: the run's key, a column per entropy fraction, and every metric."""
    row = {"strategy": record["strategy"], "robots": record["robots"], "seed": record["seed"],
           "status": record["status"], "error": record.get("error", "")}
    s = record.get("summary")
    for f in fractions:
        row[f"time_to_{f:g}_s"] = None if s is None else s["time_to_entropy_fraction_s"].get(f"{f:g}")
    if s is None:
        return row
    acc = s["accuracy"]
    free_times = {k: v for k, v in s.items() if k.startswith("time_to_") and k.endswith("_free_observed_s")}
    dist = list(s["distance_m"].values())
    per_kind = [k for robot in s["messages"].values() for k in robot.values()]
    row.update({
        "mission_time_s": s["mission_time_s"], "stop_reason": s["stop_reason"],
        "final_entropy_fraction": s["final_entropy_fraction"],
        "observed_free_share": acc["observed_free_share"], **free_times,
        "occupied_precision": acc["occupied_precision"], "occupied_recall": acc["occupied_recall"],
        "path_length_mean_m": float(np.mean(dist)), "path_lengths_m": ";".join(f"{d:.2f}" for d in dist),
        "overlap_rate": s["overlap_rate"], "workload_cv": s["workload_cv"],
        "messages": sum(k["count"] for k in per_kind),
        "bytes": sum(k["bytes"] for k in per_kind),
        "bytes_per_robot_per_min": message_rate(s["messages"], s["mission_time_s"])["bytes_per_robot_per_min"],
        "wall_time_s": s.get("wall_time_s"),
        "versions": " ".join(f"{name}=={v}" for name, v in s.get("versions", {}).items()),
    })
    return row


def mean_ci(values) -> tuple[float | None, float | None, int]:
    """Mean and half-width of its 95% t-interval over the finite values, and their count."""
    v = np.asarray([x for x in values if x is not None and math.isfinite(x)], dtype=float)
    if len(v) == 0:
        return None, None, 0
    if len(v) == 1:
        return float(v[0]), None, 1
    half = stats.t.ppf(0.975, len(v) - 1) * v.std(ddof=1) / math.sqrt(len(v))
    return float(v.mean()), float(half), len(v)


def team_percent(rows, fraction: float) -> dict:
    """Per strategy and team size > 1: team time to ``fraction`` as % of the same strategy's single robot,
    paired by seed (a seed gives every configuration the same start)."""
    col = f"time_to_{fraction:g}_s"
    single = {(r["strategy"], r["seed"]): r[col] for r in rows if r["robots"] == 1 and r.get(col)}
    out = {}
    for r in rows:
        if r["robots"] > 1 and r.get(col) and single.get((r["strategy"], r["seed"])):
            out.setdefault((r["strategy"], r["robots"]), []).append(100.0 * r[col] / single[(r["strategy"], r["seed"])])
    return {k: mean_ci(v) for k, v in sorted(out.items())}


def summary_table(rows, fraction: float, fractions=()) -> str:
    """The printed table: means with 95% intervals per configuration, then team time as % of one robot
    at ``fraction`` and at each other entropy fraction of ``fractions`` that runs reached."""
    free_time = [k for k in dict.fromkeys(k for r in rows for k in r) if k.endswith("_free_observed_s")]
    metrics = [f"time_to_{fraction:g}_s", *free_time, "mission_time_s", "observed_free_share", "occupied_precision",
               "occupied_recall", "path_length_mean_m", "overlap_rate", "bytes_per_robot_per_min", "wall_time_s"]
    groups = {}
    for r in rows:
        groups.setdefault((r["strategy"], r["robots"]), []).append(r)
    lines = ["configuration            runs ok  " + "  ".join(f"{m:>22}" for m in metrics)]
    for (strategy, n), rs in sorted(groups.items(), key=lambda kv: (kv[0][1], kv[0][0])):
        ok = [r for r in rs if r["status"] == "ok"]
        cells = []
        for m in metrics:
            mean, half, k = mean_ci([r.get(m) for r in ok])
            cells.append(f"{_fmt(mean, half):>22}" + ("" if k == len(ok) else f"({k})"))
        lines.append(f"{strategy[:18]:<18} {n:>2}r  {len(rs):>4} {len(ok):>2}  " + "  ".join(cells))
    lines.append("(n): runs that reached the value, where fewer than all")
    for f in [fraction, *[f for f in fractions if f != fraction]]:
        percent = team_percent(rows, f)
        if not percent:
            continue
        lines.append("")
        lines.append(f"team time to H = {f:g} H0 as % of one robot's (paired by seed; paper §VI-A in brackets)"
                     + ("  <- headline" if f == fraction else ""))
        for (strategy, n), (mean, half, k) in percent.items():
            paper = PAPER_TEAM_PERCENT.get(strategy) if n == 2 else None
            lines.append(f"  {strategy:<18} {n}r  {_fmt(mean, half)} %  over {k} seeds"
                         + (f"  [paper: {paper}%]" if paper else ""))
    return "\n".join(lines)


def write_tables(rows, records, out_dir: Path, fraction: float, fractions) -> None:
    """compare.csv (one row per run) and compare.json (records, table data)."""
    columns = list(dict.fromkeys(k for r in rows for k in r))
    with atomic_path(out_dir / "compare.csv") as tmp:
        with open(tmp, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=columns)
            w.writeheader()
            for r in rows:
                w.writerow({k: ("" if r.get(k) is None else r[k]) for k in columns})
    percent = {f"{f:g}": {f"{s}-{n}r": {"mean": m, "ci95": h, "seeds": k}
                          for (s, n), (m, h, k) in team_percent(rows, f).items()} for f in fractions}
    doc = {"fraction": fraction, "team_time_percent_of_single": percent[f"{fraction:g}"],
           "team_time_percent_of_single_by_fraction": percent,
           "paper_team_time_percent": PAPER_TEAM_PERCENT, "runs": rows,
           "records": [{k: v for k, v in rec.items() if k != "traceback"} for rec in records]}
    with atomic_path(out_dir / "compare.json") as tmp:
        tmp.write_text(json.dumps(doc, indent=1))


def write_plots(records, rows, out_dir: Path, fractions, fraction: float) -> None:
    """entropy.png (mean and band per configuration), time_to_fraction.png, speedup.png."""
    groups = {}
    for rec in records:
        if rec["status"] == "ok":
            groups.setdefault((rec["strategy"], rec["robots"]), []).append(rec)
    fig, ax = plt.subplots(figsize=(8, 4.5), dpi=110)
    strategies = sorted({s for s, _ in groups})
    sizes = sorted({n for _, n in groups})
    for (strategy, n), recs in sorted(groups.items()):
        t_end = max(r["entropy"][-1][0] for r in recs)
        grid = np.linspace(0, t_end, 200)
        curves = np.array([_step(np.asarray(r["entropy"]), grid) for r in recs])
        mean, sd = curves.mean(axis=0), curves.std(axis=0)
        color = f"C{strategies.index(strategy)}"          # colour: strategy; line style: team size
        ax.plot(grid, mean, color=color, ls=["-", "--", ":", "-."][sizes.index(n) % 4], label=f"{strategy}, {n} robot(s)")
        ax.fill_between(grid, mean - sd, mean + sd, color=color, alpha=0.12)
    ax.set_title("a run's entropy is held after it stops", fontsize=8)
    ax.set_xlabel("simulated time (s)"), ax.set_ylabel("team map entropy H / H0")
    ax.grid(alpha=0.3), ax.legend(fontsize=7)
    _save(fig, out_dir / "entropy.png")

    fig, ax = plt.subplots(figsize=(8, 4.5), dpi=110)
    keys = sorted({(r["strategy"], r["robots"]) for r in rows}, key=lambda k: (k[1], k[0]))
    width = 0.8 / max(len(keys), 1)
    for j, key in enumerate(keys):
        means, halves = [], []
        for f in fractions:
            m, h, _ = mean_ci([r.get(f"time_to_{f:g}_s") for r in rows if (r["strategy"], r["robots"]) == key])
            means.append(np.nan if m is None else m)
            halves.append(0 if h is None else h)
        ax.bar(np.arange(len(fractions)) + j * width, means, width, yerr=halves, label=f"{key[0]}, {key[1]}r")
    ax.set_xticks(np.arange(len(fractions)) + 0.4 - width / 2, [f"{f:g}" for f in fractions])
    ax.set_xlabel("entropy fraction H / H0"), ax.set_ylabel("time to reach it (s), mean and 95% CI")
    ax.legend(fontsize=7), ax.grid(alpha=0.3, axis="y")
    _save(fig, out_dir / "time_to_fraction.png")

    fig, ax = plt.subplots(figsize=(6, 4), dpi=110)
    col = f"time_to_{fraction:g}_s"
    for strategy in sorted({r["strategy"] for r in rows}):
        sizes = sorted({r["robots"] for r in rows if r["strategy"] == strategy})
        base, _, _ = mean_ci([r.get(col) for r in rows if r["strategy"] == strategy and r["robots"] == 1])
        if base is None:
            continue
        speed = []
        for n in sizes:
            m, _, _ = mean_ci([r.get(col) for r in rows if r["strategy"] == strategy and r["robots"] == n])
            speed.append(np.nan if m is None else base / m)
        ax.plot(sizes, speed, "-o", label=strategy)
    ax.plot([1, max(r["robots"] for r in rows)], [1, max(r["robots"] for r in rows)], "k:", label="linear")
    ax.set_xlabel("robots"), ax.set_ylabel(f"speed-up of time to H = {fraction:g} H0")
    ax.legend(fontsize=7), ax.grid(alpha=0.3)
    _save(fig, out_dir / "speedup.png")


def _step(entropy: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """Normalised entropy held from each batch to the next, sampled on ``grid``."""
    idx = np.searchsorted(entropy[:, 0], grid, side="right") - 1
    return entropy[np.clip(idx, 0, len(entropy) - 1), 1] / entropy[0, 1]


def _save(fig, path: Path) -> None:
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)


def _fmt(mean, half) -> str:
    if mean is None:
        return "n/a"
    return f"{mean:.3g}" if half is None else f"{mean:.3g} ± {half:.2g}"
