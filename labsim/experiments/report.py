"""Statistics, tables and plots of a sweep's records."""
from __future__ import annotations

import csv
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from entromap.bus import message_rate  # noqa: E402
from entromap.io.atomic import atomic_path  # noqa: E402
from labsim.experiments.intervals import mean_ci  # noqa: E402

PAPER_TEAM_PERCENT = {"coordinated": 62.4, "uncoordinated": 72.1}
"""Two-robot mission time as % of one robot's, §VI-A of the paper."""


def flatten(record: dict, fractions) -> dict:
    """One CSV row: the run's key, a column per entropy fraction, and every metric."""
    row = {"strategy": record["strategy"], "robots": record["robots"], "seed": record["seed"],
           "status": record["status"], "error": record.get("error", "")}
    s = record.get("summary")
    if s is not None:
        row.update(world=s.get("world"), sensor=s.get("sensor"))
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


PAPER_CONFIGURATION = {"world": "lab", "robots": 2}
"""Where the paper's figures apply: its lab, two robots (§VI-A); beside any other world or team they
would compare unlike with unlike."""
TABLE = (("time_to_{f}_s", "to H={f} H0 (s)", 1.0, 0), ("observed_free_share", "free seen (%)", 100.0, 1),
         ("occupied_recall", "obstacles (%)", 100.0, 1))
"""The printed table's columns: (row field, heading, scale, decimals); compare_table.csv has every metric."""
CELL = 16
CURVES_PER_PANEL = 8
"""Most strategies drawn in one panel of entropy.png: more and the curves cannot be told apart."""
NAME_WIDTH = 30
"""The longest registered strategy name, ``information-rate-uncoordinated``, in full."""


def summary_table(rows, fraction: float) -> str:
    """The printed table (at most 100 columns): per configuration, means ± 95% intervals in fixed
    point of the time to ``fraction``, the free volume seen and the obstacles' recall; then team time
    to ``fraction`` as % of one robot's, with the paper's figures beside the paper's own configuration
    only (compare.json has it at every entropy fraction, compare_table.csv every metric)."""
    f = f"{fraction:g}"
    lines = [f"{'strategy':<{NAME_WIDTH}} {'robots':>6} {'runs':>5}  "
             + "  ".join(f"{head.format(f=f):>{CELL}}" for _, head, _, _ in TABLE)]
    for (strategy, n), rs in _groups(rows):
        ok = [r for r in rs if r["status"] == "ok"]
        cells = []
        for field, _, scale, decimals in TABLE:
            mean, half, k = mean_ci([r.get(field.format(f=f)) for r in ok])
            cell = _fmt(mean, half, scale, decimals) + ("" if k == len(ok) else f" ({k})")
            cells.append(f"{cell:>{CELL}}")
        lines.append(f"{strategy:<{NAME_WIDTH}} {n:>6} {len(ok):>2}/{len(rs):<2}  " + "  ".join(cells))
    lines.append("mean ± 95% interval over the seeds; (k): only k runs reached it; free seen: share of the "
                 "free volume\nobserved; obstacles: share of the occupied voxels found (recall); every metric: "
                 "compare_table.csv")
    percent = team_percent(rows, fraction)
    if percent:
        paper = _is_paper_configuration(rows)
        lines += ["", f"team time to H = {f} H0 as % of one robot's, paired by seed (other fractions: compare.json)",
                  f"{'strategy':<{NAME_WIDTH}} {'robots':>6} {'seeds':>5}  {'team/one (%)':>13}"
                  + (f"  {'paper §VI-A (%)':>15}" if paper else "")]
        for (strategy, n), (mean, half, k) in percent.items():
            figure = PAPER_TEAM_PERCENT.get(strategy) if paper and n == PAPER_CONFIGURATION["robots"] else None
            lines.append(f"{strategy:<{NAME_WIDTH}} {n:>6} {k:>5}  {_fmt(mean, half, 1.0, 1):>13}"
                         + (f"  {figure:>15.1f}" if figure else ""))
    return "\n".join(lines)


def table_rows(rows, fractions) -> list[dict]:
    """The wide table, one row per configuration: runs, and every metric's mean, 95% half-width and
    count (compare_table.csv)."""
    metrics = [k for k in dict.fromkeys(k for r in rows for k in r)
               if k not in ("strategy", "robots", "seed", "status", "error", "stop_reason", "path_lengths_m",
                            "world", "sensor", "versions")]
    out = []
    for (strategy, n), rs in _groups(rows):
        ok = [r for r in rs if r["status"] == "ok"]
        row = {"strategy": strategy, "robots": n, "runs": len(rs), "ok": len(ok)}
        for m in metrics:
            row[f"{m}_mean"], row[f"{m}_ci95"], row[f"{m}_n"] = mean_ci([r.get(m) for r in ok])
        out.append(row)
    return out


def _groups(rows):
    """Rows by (strategy, team size), smaller teams first, in the sweep's strategy order."""
    order = list(dict.fromkeys(r["strategy"] for r in rows))
    groups = {}
    for r in rows:
        groups.setdefault((r["strategy"], r["robots"]), []).append(r)
    return sorted(groups.items(), key=lambda kv: (kv[0][1], order.index(kv[0][0])))


def _is_paper_configuration(rows) -> bool:
    """Whether the sweep ran in the paper's world (its figures are for the lab's two-robot team)."""
    worlds = {r.get("world") for r in rows if r["status"] == "ok"}
    return worlds == {PAPER_CONFIGURATION["world"]}


def write_tables(rows, records, out_dir: Path, fraction: float, fractions) -> None:
    """compare.csv (one row per run), compare_table.csv (the wide table: one row per configuration)
    and compare.json (records, table data)."""
    _write_csv(out_dir / "compare.csv", rows)
    _write_csv(out_dir / "compare_table.csv", table_rows(rows, fractions))
    percent = {f"{f:g}": {f"{s}-{n}r": {"mean": m, "ci95": h, "seeds": k}
                          for (s, n), (m, h, k) in team_percent(rows, f).items()} for f in fractions}
    doc = {"fraction": fraction, "team_time_percent_of_single": percent[f"{fraction:g}"],
           "team_time_percent_of_single_by_fraction": percent,
           "paper_team_time_percent": PAPER_TEAM_PERCENT, "runs": rows,
           "records": [{k: v for k, v in rec.items() if k != "traceback"} for rec in records]}
    with atomic_path(out_dir / "compare.json") as tmp:
        tmp.write_text(json.dumps(doc, indent=1))


def _write_csv(path: Path, rows) -> None:
    columns = list(dict.fromkeys(k for r in rows for k in r))
    with atomic_path(path) as tmp:
        with open(tmp, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=columns)
            w.writeheader()
            for r in rows:
                w.writerow({k: ("" if r.get(k) is None else r[k]) for k in columns})


def write_plots(records, rows, out_dir: Path, fractions, fraction: float) -> None:
    """entropy.png (mean and band per configuration), time_to_fraction.png, speedup.png."""
    entropy_facets(records, out_dir / "entropy.png")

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


def strategy_bands(strategies: list) -> list[list]:
    """The strategies in groups of at most :data:`CURVES_PER_PANEL`, one row of panels each, in the
    sweep's order (one empty group for no strategy)."""
    return [strategies[i:i + CURVES_PER_PANEL] for i in range(0, len(strategies), CURVES_PER_PANEL)] or [[]]


def entropy_facets(records, path: Path) -> None:
    """Mean team-map entropy (and ±1 sd band) against time: a column of panels per team size, a row
    per group of at most :data:`CURVES_PER_PANEL` strategies (each strategy one colour throughout),
    the legend beside the panels, off the data."""
    groups = {}
    for rec in records:
        if rec["status"] == "ok":
            groups.setdefault((rec["strategy"], rec["robots"]), []).append(rec)
    sizes = sorted({n for _, n in groups})
    bands = strategy_bands(list(dict.fromkeys(s for s, _ in groups)))
    fig, axes = plt.subplots(len(bands), max(len(sizes), 1), figsize=(3.6 * max(len(sizes), 1) + 3.2,
                             2.9 * len(bands) + 0.6), dpi=110, sharex=True, sharey=True, squeeze=False)
    for row, band in enumerate(bands):
        for col, n in enumerate(sizes):
            ax = axes[row, col]
            for j, strategy in enumerate(band):
                recs = groups.get((strategy, n))
                if not recs:
                    continue
                grid = np.linspace(0, max(r["entropy"][-1][0] for r in recs), 200)
                curves = np.array([_step(np.asarray(r["entropy"]), grid) for r in recs])
                mean, sd = curves.mean(axis=0), curves.std(axis=0)
                ax.plot(grid, mean, color=f"C{j}", lw=1.3, label=strategy)
                ax.fill_between(grid, mean - sd, mean + sd, color=f"C{j}", alpha=0.12)
            ax.set_title(f"{n} robot{'s' if n > 1 else ''}", fontsize=9)
            ax.grid(alpha=0.3)
            ax.tick_params(labelsize=7)
            if row == len(bands) - 1:
                ax.set_xlabel("simulated time (s)", fontsize=8)
            if col == 0:
                ax.set_ylabel("team map H / H0", fontsize=8)
        handles, labels = [], []
        for ax in axes[row]:
            for h, lab in zip(*ax.get_legend_handles_labels()):
                if lab not in labels:
                    handles.append(h), labels.append(lab)
        axes[row, -1].legend(handles, labels, fontsize=7, loc="upper left", bbox_to_anchor=(1.03, 1.0),
                             borderaxespad=0, title="strategy (mean ± 1 sd)", title_fontsize=7)
    fig.suptitle("team map entropy over the seeds (a run's entropy is held after it stops)", fontsize=9)
    _save(fig, path)


def _step(entropy: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """Normalised entropy held from each batch to the next, sampled on ``grid``."""
    idx = np.searchsorted(entropy[:, 0], grid, side="right") - 1
    return entropy[np.clip(idx, 0, len(entropy) - 1), 1] / entropy[0, 1]


def _save(fig, path: Path) -> None:
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)


def _fmt(mean, half, scale: float = 1.0, decimals: int = 1) -> str:
    """``mean ± half`` in fixed point (``scale`` times, ``decimals`` places), ``n/a`` with no value."""
    if mean is None:
        return "n/a"
    text = f"{scale * mean:.{decimals}f}"
    return text if half is None else f"{text} ± {scale * half:.{decimals}f}"
