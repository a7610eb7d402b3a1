"""Cooperation where it counts: each coordinated method against its uncoordinated twin, paired by seed.

The sweep of issue 25, run through ``entromap compare``: every cell is one compare folder
``OUT/<world>-<deploy>-<radio>-<n>r`` (its runs/ keep each finished mission, so the same command
resumes), holding every strategy of the pairs for that team; ``OUT/<world>-<deploy>-ideal-1r`` holds
one robot running each twin, the denominator of "share of one robot's time" (one robot sends nothing,
so the radio does not matter to it). Missions run ray cast until the team map observed 99 % of the
reachable free volume (``stop_at_reachable_free``; ``stop_entropy_fraction`` 0.05, out of reach
first) or ``max_time_s``. Seeds run in steps of ``--seed-step``, every strategy of a cell before
the next step, so a sweep cut short leaves whole pairs.

Per cell and pair (``cooperation_stats``): the paired ratio coordinated / twin of the time to 99 %
of the reachable free volume (geometric mean of the per-seed ratios, 95 % t-interval on the log
ratios), wins and losses, TOST at ±5 %; the time to 0.5 H0 where reached (how many did); the team's
times as % of one robot's; redundant entropy, bytes per robot per minute, the radio's delivery
ratio, and the largest share of a mission a robot was idle (summary.json's ``idle_s``).

Usage: ``.venv/bin/python benchmarks/bench_cooperation.py [--cells 'lab-*,tworooms-entrance-ideal-2r']
[--pairs information-rate,coordinated:uncoordinated] [--seeds 20] [--seed-step 5] [--workers 2]
[--out runs/cooperation] [--csv benchmarks/results/cooperation.csv] [--no-run] [--no-single] [--list]``. ``--cells``
takes cell names or shell patterns (``--list`` prints them); a pair is ``S`` (S against its twin)
or ``S:T``; ``--seeds`` caps every cell's seed count. ``--no-run`` only reads the folders and
writes the CSV; ``--no-single`` skips the one-robot runs (long in the
large worlds), whose shares are then left blank. The stored sweep is rendered by ``render_results.py`` into docs/results/cooperation.md.
"""
from __future__ import annotations

import argparse
import csv
import fnmatch
import json
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

HERE = Path(__file__).resolve().parent
if str(HERE) not in sys.path:              # run as a script, or imported by render_results
    sys.path.insert(0, str(HERE))
from cooperation_stats import paired_ratio, share_of_single  # noqa: E402

ROOT = HERE.parent
PAIRS = "information-rate,coordinated:uncoordinated,information-rate-assigned"
REACHABLE = "time_to_0.99_reachable_free_observed_s"
BULK = "time_to_0.9_reachable_free_observed_s"
"""The time to 90 % of the reachable free volume (the missions' ``free_volume_fraction``): the bulk of
the work, before the last tenth (which takes 35-70 % of a mission to 99 %)."""
HALF = "0.5"
BASE = {"sensor": "raycast", "stop_at_reachable_free": True, "stop_entropy_fraction": 0.05, "max_time_s": 1800.0}
"""Every cell's mission: ray cast, stopped at 99 % of the reachable free volume or 1 800 s simulated."""


@dataclass(frozen=True)
class Cell:
    world: str
    robots: int
    seeds: int
    deploy: str = "entrance"
    radio: str = "ideal"

    @property
    def name(self) -> str:
        return f"{self.world}-{self.deploy}-{self.radio}-{self.robots}r"

    @property
    def baseline(self) -> "Cell | None":
        """The entrance, ideal-radio cell this one's deployment or radio is measured against (None: it is one)."""
        same = Cell(self.world, self.robots, self.seeds)
        return None if same == self else same

    @property
    def single(self) -> "Cell":
        """The one-robot cell its shares are taken against."""
        return Cell(self.world, 1, self.seeds, self.deploy, "ideal")


def issue_cells() -> list[Cell]:
    """The cells of issue 25 in its order: entrance and the ideal radio, then the indoor radio (lab and
    offices with 4 robots, and the floor with 8, whose links do drop) and the world's start poses on lab
    and offices with 4 robots."""
    cells = [Cell(w, n, 20) for w in ("lab", "tworooms") for n in (2, 4)]
    cells += [Cell(w, n, 10) for w in ("offices", "hall") for n in (4, 8)]
    cells += [Cell("floor", n, 10) for n in (8, 16)]
    cells += [Cell(w, 4, 10, radio="indoor") for w in ("lab", "offices")] + [Cell("floor", 8, 10, radio="indoor")]
    cells += [Cell(w, 4, 10, deploy="starts") for w in ("lab", "offices")]
    return cells


def twin_of(strategy: str) -> str:
    """A coordinated strategy's uncoordinated twin (the paper's ``coordinated`` has ``uncoordinated``)."""
    return "uncoordinated" if strategy == "coordinated" else f"{strategy}-uncoordinated"


def parse_pairs(text: str) -> list[tuple[str, str]]:
    """``S`` or ``S:T``, comma-separated, to (coordinated, twin) pairs, each strategy checked."""
    from entromap.explore.selection import STRATEGIES
    pairs = []
    for item in filter(None, (p.strip() for p in text.split(","))):
        a, _, b = item.partition(":")
        pair = (a, b or twin_of(a))
        for s in pair:
            if s not in STRATEGIES:
                raise SystemExit(f"--pairs: unknown strategy {s!r} (known: {', '.join(sorted(STRATEGIES))})")
        pairs.append(pair)
    if not pairs:
        raise SystemExit("--pairs: no pair given")
    return pairs


def select_cells(patterns: str | None, cells: list[Cell]) -> list[Cell]:
    """The cells whose names match one of the comma-separated patterns (all when None)."""
    if patterns is None:
        return cells
    wanted = [p.strip() for p in patterns.split(",") if p.strip()]
    chosen = [c for c in cells if any(fnmatch.fnmatchcase(c.name, p) for p in wanted)]
    unmatched = [p for p in wanted if not any(fnmatch.fnmatchcase(c.name, p) for c in cells)]
    if unmatched:
        raise SystemExit(f"--cells: {', '.join(unmatched)} match no cell (--list shows them)")
    return chosen


def base_config(out: Path, cell: Cell) -> Path:
    """The cell's base mission TOML under ``out`` (written when missing)."""
    path = out / f"base-{cell.deploy}-{cell.radio}.toml"
    if not path.exists():
        out.mkdir(parents=True, exist_ok=True)
        lines = [f"{k} = {json.dumps(v)}" for k, v in BASE.items()]
        lines += ["", "[deploy]", f'mode = "{cell.deploy}"', "", "[channel]", f'preset = "{cell.radio}"', ""]
        tmp = path.with_suffix(".partial")
        tmp.write_text("\n".join(lines))
        tmp.rename(path)
    return path


def run_cells(cells: list[tuple[Cell, list[str]]], seeds: int, out: Path, workers: int, step: int) -> None:
    """``entromap compare`` on each (cell, strategies), seeds 0..k-1 for k = step, 2 step, ... seeds: every
    cell of a step before the next (each call resumes the folder's runs)."""
    for k in [*range(step, seeds, step), seeds]:
        for cell, strategies in cells:
            cmd = [sys.executable, "-m", "cli.main", "compare", "--config", str(base_config(out, cell)),
                   "--world", cell.world, "--robots", str(cell.robots), "--strategies", ",".join(strategies),
                   "--seeds", str(k), "--workers", str(workers), "--out", str(out / cell.name)]
            print("$", " ".join(cmd), flush=True)
            subprocess.run(cmd, cwd=ROOT, check=True)


def records(folder: Path) -> dict[tuple[str, int], dict]:
    """The finished runs of a compare folder by (strategy, seed)."""
    out = {}
    for path in sorted((folder / "runs").glob("*.json")) if folder.is_dir() else []:
        rec = json.loads(path.read_text())
        if rec["status"] == "ok":
            out[(rec["strategy"], rec["seed"])] = rec
    return out


def _metric(rec: dict | None, name: str):
    if rec is None:
        return None
    s = rec["summary"]
    if name in (REACHABLE, BULK):
        return s.get(name)
    if name == HALF:
        return s["time_to_entropy_fraction_s"].get(HALF)
    if name == "redundant_entropy_bits":
        return s.get("redundant_entropy_bits")
    if name == "bytes_per_robot_per_min":
        return s["message_rate"]["bytes_per_robot_per_min"]
    if name == "delivery_ratio":
        return (s.get("radio") or {}).get("delivery_ratio")
    if name == "idle_share":
        return max(s["idle_s"].values(), default=0.0) / s["mission_time_s"] if s["mission_time_s"] else None
    raise KeyError(name)


def _mean(values) -> float | None:
    v = [x for x in values if x is not None]
    return sum(v) / len(v) if v else None


def analyse(cell: Cell, pair: tuple[str, str], runs: dict, single: dict, baseline: dict | None = None) -> dict | None:
    """One CSV row for the cell and pair, over the seeds both methods finished; None when none did.
    ``baseline``: the runs of the entrance, ideal-radio cell of the same world and team, which each
    method's time to 99 % is paired with (``vs_baseline_*``: this cell's over the baseline's)."""
    coord, twin = pair
    seeds = sorted(sd for (s, sd) in runs if s == coord and (twin, sd) in runs)
    if not seeds:
        return None
    a = [runs[(coord, sd)] for sd in seeds]
    b = [runs[(twin, sd)] for sd in seeds]
    one = [single.get((twin, sd)) for sd in seeds]
    r = paired_ratio([_metric(x, REACHABLE) for x in a], [_metric(x, REACHABLE) for x in b])
    half = paired_ratio([_metric(x, HALF) for x in a], [_metric(x, HALF) for x in b])
    bulk = paired_ratio([_metric(x, BULK) for x in a], [_metric(x, BULK) for x in b])
    row = {"world": cell.world, "robots": cell.robots, "deploy": cell.deploy, "radio": cell.radio,
           "coordinated": coord, "twin": twin, "seeds": len(seeds), "paired_99": r.n,
           "reached_99_coordinated": sum(_metric(x, REACHABLE) is not None for x in a),
           "reached_99_twin": sum(_metric(x, REACHABLE) is not None for x in b),
           "time_99_coordinated_s": _mean(_metric(x, REACHABLE) for x in a),
           "time_99_twin_s": _mean(_metric(x, REACHABLE) for x in b),
           "ratio_99": r.ratio, "ratio_99_lo": r.lo, "ratio_99_hi": r.hi, "sooner_99_percent": r.sooner_percent,
           "wins": r.wins, "losses": r.losses, "ties": r.ties, "tost_p": r.tost_p, "verdict": r.verdict,
           "reached_half_coordinated": sum(_metric(x, HALF) is not None for x in a),
           "reached_half_twin": sum(_metric(x, HALF) is not None for x in b),
           "time_half_coordinated_s": _mean(_metric(x, HALF) for x in a),
           "time_half_twin_s": _mean(_metric(x, HALF) for x in b), "ratio_half": half.ratio,
           "time_90_coordinated_s": _mean(_metric(x, BULK) for x in a),
           "time_90_twin_s": _mean(_metric(x, BULK) for x in b),
           "ratio_90": bulk.ratio, "ratio_90_lo": bulk.lo, "ratio_90_hi": bulk.hi}
    for side, runs_ in (("coordinated", a), ("twin", b)):
        for metric, col in ((REACHABLE, "share_99"), (HALF, "share_half")):
            mean, hw, n = share_of_single([_metric(x, metric) for x in runs_], [_metric(x, metric) for x in one])
            row[f"{col}_{side}_percent"], row[f"{col}_{side}_hw"], row[f"{col}_{side}_n"] = mean, hw, n
        row[f"redundant_bits_{side}"] = _mean(_metric(x, "redundant_entropy_bits") for x in runs_)
        row[f"bytes_per_robot_per_min_{side}"] = _mean(_metric(x, "bytes_per_robot_per_min") for x in runs_)
        row[f"delivery_ratio_{side}"] = _mean(_metric(x, "delivery_ratio") for x in runs_)
        row[f"idle_share_max_{side}"] = max((_metric(x, "idle_share") or 0.0 for x in runs_), default=None)
        method = coord if side == "coordinated" else twin
        base = [(baseline or {}).get((method, sd)) for sd in seeds]
        vs = paired_ratio([_metric(x, REACHABLE) for x in runs_], [_metric(x, REACHABLE) for x in base])
        row[f"vs_baseline_{side}"], row[f"vs_baseline_{side}_lo"], row[f"vs_baseline_{side}_hi"] = vs.ratio, vs.lo, vs.hi
        row[f"vs_baseline_{side}_n"] = vs.n if baseline is not None else None
    versions = {json.dumps(x["summary"].get("versions", {}), sort_keys=True) for x in a + b}
    row["versions"] = ";".join(f"{k}={v}" for vs in sorted(versions) for k, v in json.loads(vs).items())
    return row


def write_csv(rows: list[dict], path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".partial")
    with open(tmp, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows({k: _cell_text(v) for k, v in row.items()} for row in rows)
    tmp.rename(path)


def _cell_text(v):
    return "" if v is None else (f"{v:.6g}" if isinstance(v, float) else v)


def _ratio_text(row: dict, at: str) -> str:
    """The paired ratio at ``at`` % of the reachable free volume with its interval ("—" when the row has none)."""
    v, lo, hi = (row.get(f"ratio_{at}{k}") for k in ("", "_lo", "_hi"))
    if v in ("", None):
        return "—"
    return f"{float(v):.3f}" + (f" ({float(lo):.3f}–{float(hi):.3f})" if lo not in ("", None) else "")


def _pct(v, hw=None, n=None) -> str:
    if v in ("", None):
        return "—"
    text = f"{float(v):.1f}" + (f" ± {float(hw):.1f}" if hw not in ("", None) else "")
    return text + (f" ({n})" if n not in ("", None) else "")


def table(rows: list[dict]) -> str:
    """The page's tables from the CSV's rows (strings or numbers)."""
    def num(v):
        return None if v in ("", None) else float(v)

    head = ["| world | robots | deploy | radio | pair | seeds | to 99 % reachable, s | ratio (95 % CI) | "
            "wins / losses | TOST ±5 % | to 90 % reachable, s: ratio (95 % CI) | to 0.5 H0, s (reached) | "
            "share of one robot's, % (99 % / 0.5 H0) | redundant, kbit | kB/robot/min | delivery | max idle, % |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    lines = list(head)
    for r in rows:
        pair = f"{r['coordinated']} / {r['twin']}"
        t99 = f"{_num(r['time_99_coordinated_s'])} / {_num(r['time_99_twin_s'])}"
        ratio = _ratio_text(r, "99")
        bulk = (f"{_num(r.get('time_90_coordinated_s'))} / {_num(r.get('time_90_twin_s'))}: "
                f"{_ratio_text(r, '90')}")
        half = (f"{_num(r['time_half_coordinated_s'])} ({r['reached_half_coordinated']}) / "
                f"{_num(r['time_half_twin_s'])} ({r['reached_half_twin']})")
        share = (f"{_pct(r['share_99_coordinated_percent'], r['share_99_coordinated_hw'])} vs "
                 f"{_pct(r['share_99_twin_percent'], r['share_99_twin_hw'])} / "
                 f"{_pct(r['share_half_coordinated_percent'], None, r['share_half_coordinated_n'])} vs "
                 f"{_pct(r['share_half_twin_percent'], None, r['share_half_twin_n'])}")
        red = f"{_num(r['redundant_bits_coordinated'], 1e-3)} / {_num(r['redundant_bits_twin'], 1e-3)}"
        rate = f"{_num(r['bytes_per_robot_per_min_coordinated'], 1e-3)} / {_num(r['bytes_per_robot_per_min_twin'], 1e-3)}"
        deliv = f"{_num(r['delivery_ratio_coordinated'], 1, 3)} / {_num(r['delivery_ratio_twin'], 1, 3)}"
        idle = f"{_num(r['idle_share_max_coordinated'], 100)} / {_num(r['idle_share_max_twin'], 100)}"
        lines.append(f"| {r['world']} | {r['robots']} | {r['deploy']} | {r['radio']} | {pair} | {r['seeds']} | "
                     f"{t99} | {ratio} | {r['wins']} / {r['losses']} | {r['verdict']} | {bulk} | {half} | {share} | "
                     f"{red} | {rate} | {deliv} | {idle} |")
    against = [r for r in rows if r["vs_baseline_coordinated_n"] not in ("", None)]
    if against:
        lines += ["", "Against the same world and team from the entrance with the ideal radio, paired by seed "
                  "(time to 99 % of the reachable free volume, this cell's / the baseline's; geometric mean, "
                  "95 % interval):", "",
                  "| world | robots | deploy | radio | method | seeds | reached 99 % | ratio to entrance, ideal |",
                  "|---|---|---|---|---|---|---|---|"]
        for r in against:
            for side, method in (("coordinated", r["coordinated"]), ("twin", r["twin"])):
                v, lo, hi = (num(r[f"vs_baseline_{side}{k}"]) for k in ("", "_lo", "_hi"))
                text = "—" if v is None else f"{v:.3f}" + (f" ({lo:.3f}–{hi:.3f})" if lo is not None else "")
                lines.append(f"| {r['world']} | {r['robots']} | {r['deploy']} | {r['radio']} | {method} | "
                             f"{r[f'vs_baseline_{side}_n']} | {r[f'reached_99_{side}']} of {r['seeds']} | {text} |")
    legend = ("Each cell \"a / b\" is the coordinated method's, then its twin's (means over the seeds both "
              "finished). Ratio: geometric mean of the per-seed ratios coordinated / twin of the time to 99 % of "
              "the reachable free volume, with the 95 % t-interval of the log ratios; below 1 the coordinated "
              "method is faster; the same at 90 % of it, the bulk of the work before the last tenth. TOST: two one-sided t-tests on the log ratios against ±5 %, α = 0.05 "
              "(\"different\": not equivalent and the paired t-test rejects a ratio of 1). Share of one robot's: "
              "the team's time as % of one robot's running the twin, same seed (mean ± 95 % t half-width; "
              "in brackets, how many seeds reached 0.5 H0 both as a team and alone). Max idle: the largest "
              "share of a mission one robot spent idle (summary.json's `idle_s`).")
    return "\n".join([legend, "", *lines])


def write_sidecar(rows: list[dict], csv_path: Path, command: str) -> None:
    """``X.meta.json`` beside the CSV: title, command, commit and versions; its notes are kept."""
    from labsim.provenance import source_commit
    path = csv_path.with_suffix(".meta.json")
    old = json.loads(path.read_text()) if path.exists() else {}
    versions = dict(p.split("=", 1) for r in rows for p in r["versions"].split(";") if p)
    meta = {"title": "Cooperation where it counts: coordinated methods against their uncoordinated twins",
            "command": command, "commit": source_commit(), "versions": versions or None,
            "notes": old.get("notes", "")}
    tmp = path.with_suffix(".partial")
    tmp.write_text(json.dumps(meta, indent=2, ensure_ascii=False) + "\n")
    tmp.rename(path)


def plot(rows: list[dict], path: Path) -> None:
    """The paired ratios with their intervals, one line per cell and pair, against the ±5 % band."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    shown = [r for r in rows if r["ratio_99"] is not None]
    fig, ax = plt.subplots(figsize=(7, 0.3 * len(shown) + 1.2))
    for y, r in enumerate(shown):
        lo, hi = r["ratio_99_lo"] or r["ratio_99"], r["ratio_99_hi"] or r["ratio_99"]
        ax.errorbar(r["ratio_99"], y, xerr=[[r["ratio_99"] - lo], [hi - r["ratio_99"]]], fmt="o", color="C0")
    ax.axvspan(0.95, 1.05, color="0.9")
    ax.axvline(1.0, color="0.5", lw=0.8)
    ax.axvline(0.8, color="C3", lw=0.8, ls="--")
    ax.set_yticks(range(len(shown)), [f"{r['world']} {r['robots']}r {r['deploy']} {r['radio']}: {r['coordinated']}"
                                      for r in shown], fontsize=7)
    ax.invert_yaxis()
    ax.set_xlabel("time to 99 % of the reachable free volume, coordinated / twin (95 % CI)\ngrey: ±5 %; dashed: 20 % sooner")
    fig.tight_layout()
    tmp = path.with_name(f".{path.name}.partial")
    fig.savefig(tmp, format="png", dpi=100, metadata={"Software": None})
    plt.close(fig)
    tmp.rename(path)


def _num(v, scale: float = 1.0, digits: int = 1) -> str:
    return "—" if v in ("", None) else f"{float(v) * scale:.{digits}f}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cells", help="comma-separated cell names or shell patterns [default: every cell]")
    ap.add_argument("--pairs", default=PAIRS, help=f"S or S:T, comma-separated [default: {PAIRS}]")
    ap.add_argument("--seeds", type=int, help="this many seeds per cell [default: the cell's, 20 or 10]")
    ap.add_argument("--seed-step", type=int, default=5, help="seeds run in steps of this many [default: 5]")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", type=Path, default=ROOT / "runs" / "cooperation")
    ap.add_argument("--csv", type=Path, default=HERE / "results" / "cooperation.csv")
    ap.add_argument("--no-run", action="store_true", help="only read the folders and write the CSV")
    ap.add_argument("--no-single", action="store_true",
                    help="skip the one-robot runs (the shares of one robot's time are then left out)")
    ap.add_argument("--list", action="store_true", help="print the cells and exit")
    a = ap.parse_args()
    if a.seeds is not None and a.seeds < 1 or a.seed_step < 1 or a.workers < 1:
        raise SystemExit("--seeds, --seed-step and --workers must be at least 1")
    cells = select_cells(a.cells, issue_cells())
    if a.list:
        print("\n".join(f"{c.name} ({c.seeds} seeds)" for c in issue_cells()))
        return
    pairs = parse_pairs(a.pairs)
    strategies = list(dict.fromkeys(s for p in pairs for s in p))
    twins = list(dict.fromkeys(t for _, t in pairs))
    if not a.no_run:
        for cell in cells:
            seeds = a.seeds or cell.seeds
            jobs = [(cell, strategies)] + ([] if a.no_single else [(cell.single, twins)])
            run_cells(jobs, seeds, a.out, a.workers, a.seed_step)
    rows = []
    for cell in issue_cells():                 # the CSV holds every cell measured so far
        runs, single = records(a.out / cell.name), records(a.out / cell.single.name)
        baseline = records(a.out / cell.baseline.name) if cell.baseline else None
        rows += [row for pair in pairs if (row := analyse(cell, pair, runs, single, baseline))]
    if not rows:
        raise SystemExit(f"no finished pair of runs under {a.out}")
    write_csv(rows, a.csv)
    write_sidecar(rows, a.csv, " ".join([".venv/bin/python benchmarks/bench_cooperation.py", *sys.argv[1:]]))
    plot(rows, a.csv.with_suffix(".png"))
    print(table(rows))
    print(f"\n{len(rows)} rows in {a.csv}")


if __name__ == "__main__":
    main()
