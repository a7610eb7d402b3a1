"""Render every results table from ``benchmarks/results/*.csv`` into the pages of ``docs/results/``.

Results are generated, never typed: each CSV becomes one page holding its table (computed by the
benchmark script that wrote the CSV), the command that produced it, the commit and the package
versions. Where these come from:

- columns of the CSV itself: ``commit`` (a row's commit) and ``versions`` (a JSON object
  ``{"numpy": "2.1.3", ...}`` or ``numpy=2.1.3;scipy=1.14.1``), shown as the distinct values found;
- else a sidecar ``X.meta.json`` beside ``X.csv`` (see ``SIDECAR_KEYS``)::

      {"title": "Coordination in the lab",                   # the page's heading
       "command": ".venv/bin/python benchmarks/bench_coordination.py --worlds lab ...",
       "commit": "bd94c60",                                    # null: not recorded
       "versions": {"numpy": "2.1.3", "pybullet": "3.2.7"},    # null: not recorded
       "pair_with": ["coordination_lab.csv"],                  # CSVs whose rows this one is paired with
       "fraction": 0.7,                                        # the entropy fraction of the sweep
       "notes": "One paragraph of context, plain Markdown."}

  A column of the CSV wins over the sidecar's value. Anything missing reads "not recorded".

Usage: ``.venv/bin/python benchmarks/render_results.py [--out docs/results] [--check]``; ``--check``
writes nothing and exits 1 when a page differs from what the CSVs give (the test suite runs it).
"""
from __future__ import annotations

import argparse
import csv
import json
import shutil
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results"
PAGES = HERE.parent / "docs" / "results"
SIDECAR_KEYS = {"title", "command", "commit", "versions", "pair_with", "fraction", "notes"}
NOT_RECORDED = "not recorded"
FRACTIONS = (0.9, 0.8, 0.7, 0.6, 0.5)


def read_rows(path: Path) -> list[dict]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def sidecar(csv_path: Path) -> dict:
    """The CSV's ``.meta.json`` (empty when there is none); ValueError naming the file when malformed."""
    path = csv_path.with_suffix(".meta.json")
    if not path.exists():
        return {}
    try:
        meta = json.loads(path.read_text())
    except json.JSONDecodeError as e:
        raise ValueError(f"{path}: not JSON ({e})") from None
    if not isinstance(meta, dict):
        raise ValueError(f"{path}: must hold a JSON object")
    unknown = set(meta) - SIDECAR_KEYS
    if unknown:
        raise ValueError(f"{path}: unknown keys {sorted(unknown)}; known: {sorted(SIDECAR_KEYS)}")
    if meta.get("versions") is not None and not isinstance(meta["versions"], dict):
        raise ValueError(f"{path}: 'versions' must be an object of package: version, or null")
    return meta


def _versions_text(value) -> str:
    if isinstance(value, dict):
        return ", ".join(f"{k} {v}" for k, v in sorted(value.items()))
    text = str(value).strip()
    if text.startswith("{"):
        return _versions_text(json.loads(text))
    if "==" in text:                       # compare.csv's column: name==version, space-separated
        return ", ".join(p.replace("==", " ") for p in text.split())
    return ", ".join(p.replace("=", " ") for p in text.split(";") if p)


def provenance(rows: list[dict], meta: dict) -> dict[str, str]:
    """Command, commit and versions as shown on the page: the CSV's columns first, then the sidecar."""
    def column(name):
        values = sorted({r[name] for r in rows if r.get(name)})
        return values or None

    commits = column("commit")
    versions = column("versions")
    return {
        "command": f"`{meta['command']}`" if meta.get("command") else NOT_RECORDED,
        "commit": ", ".join(f"`{c}`" for c in commits) if commits
        else (f"`{meta['commit']}`" if meta.get("commit") else NOT_RECORDED),
        "versions": "; ".join(_versions_text(v) for v in versions) if versions
        else (_versions_text(meta["versions"]) if meta.get("versions") else NOT_RECORDED),
    }


def kind(rows: list[dict]) -> str:
    """Which benchmark wrote the CSV, from its columns."""
    columns = set(rows[0]) if rows else set()
    if {"ratio_99", "verdict"} <= columns:
        return "cooperation"
    if {"t97_s", "low_t99_s"} <= columns:
        return "tail"
    if {"h_5844", "count_cap"} <= columns:
        return "evidence"
    if "time_to_fraction_s" in columns:
        return "coordination"
    if "time_to_0.99_reachable_s" in columns:
        return "navigation"
    if "status" in columns and any(c.startswith("time_to_0.") for c in columns):
        return "compare"
    if "peak_rss_mb" in columns and "wall_per_sim_s" in columns:
        return "scale"
    if {"command", "wall_s_median", "cpu_s_median", "target_s"} <= columns:
        return "cli"
    if {"share_of_wall", "remaining_s", "eta_s"} <= columns:
        return "eta"
    if "cpu_ms_median" in columns:
        return "selection"
    if {"query", "ms_median", "settled_share"} <= columns:
        return "planning"
    if {"reachable_voxels", "free_voxels"} <= columns:
        return "reachable"
    raise ValueError(f"unknown results columns {sorted(columns)}")


def _number(v):
    return None if v in ("", None) else float(v)


def _ci(values) -> str:
    from labsim.experiments.intervals import mean_ci
    mean, half, n = mean_ci(values)
    if mean is None:
        return "—"
    return f"{mean:.1f} ± {half:.1f}" if half is not None else f"{mean:.1f}"


def compare_tables(rows: list[dict]) -> str:
    """``entromap compare`` rows: time to each entropy fraction, and the team's as % of one robot's (paired
    by seed with the one-robot rows; with one robot every strategy of the sweep chooses alike)."""
    ok = [r for r in rows if r["status"] == "ok"]
    fractions = [f for f in FRACTIONS if f"time_to_{f:g}_s" in rows[0]]
    configs = sorted({(int(r["robots"]), r["strategy"]) for r in ok})
    single = {r["seed"]: r for r in ok if int(r["robots"]) == 1}
    head = " | ".join(f"{f:g} H0" for f in fractions)
    lines = ["Time to each entropy fraction, s (mean ± 95 % t half-width; runs that reached it):", "",
             f"| strategy | robots | runs | {head} | kB/robot/min |", "|---|---|---|" + "---|" * len(fractions) + "---|"]
    team = [f"| strategy | robots | {head} |", "|---|---|" + "---|" * len(fractions)]
    for n, strategy in configs:
        group = [r for r in ok if (int(r["robots"]), r["strategy"]) == (n, strategy)]
        cells = []
        for f in fractions:
            reached = [_number(r[f"time_to_{f:g}_s"]) for r in group if _number(r[f"time_to_{f:g}_s"])]
            cells.append(_ci(reached) + ("" if len(reached) == len(group) else f" ({len(reached)})"))
        rate = _ci([_number(r["bytes_per_robot_per_min"]) / 1000 for r in group])
        lines.append(f"| {strategy} | {n} | {len(group)} | {' | '.join(cells)} | {rate} |")
        if n > 1 and single:
            share = []
            for f in fractions:
                col = f"time_to_{f:g}_s"
                share.append(_ci([100 * _number(r[col]) / _number(single[r["seed"]][col]) for r in group
                                  if r["seed"] in single and _number(r[col]) and _number(single[r["seed"]][col])]))
            team.append(f"| {strategy} | {n} | {' | '.join(share)} |")
    if len(team) > 2:
        lines += ["", "Team time as % of one robot's, paired by seed:", "", *team]
    return "\n".join(lines)


def scale_table(rows: list[dict]) -> str:
    """``benchmarks/bench_scale.py`` rows: one per world and team, the median of its rounds."""
    import bench_scale
    rounds = {}
    for r in rows:
        rounds[bench_scale.cell(r)] = rounds.get(bench_scale.cell(r), 0) + 1
    lines = ["| world | robots | rounds | voxels of bounds | observed | peak RSS, MB | wall s per simulated s | "
             "selection ms (median / p95) | the robot's choice, ms (median / p95) | planning ms (median / p95) | "
             "bus, MB |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in bench_scale.cell_medians(rows):
        lines.append(f"| {r['world']} | {r['robots']} | {rounds[bench_scale.cell(r)]} | {int(r['bounds_voxels']):,} | "
                     f"{int(r['observed_voxels']):,} | {float(r['peak_rss_mb']):.0f} | {float(r['wall_per_sim_s']):.3g} | "
                     f"{float(r['selection_ms_median']):.0f} / {float(r['selection_ms_p95']):.0f} | "
                     f"{_choice(r)} | "
                     f"{float(r['planning_ms_median']):.1f} / {float(r['planning_ms_p95']):.1f} | "
                     f"{int(r['bus_bytes']) / 1e6:.1f} |")
    return "\n".join(lines)


def _choice(row: dict) -> str:
    """The robot's choice (a selection less the mission's replay without teammates), median / p95 ms;
    — in rows measured before it was."""
    if row.get("choice_ms_median") in ("", None):
        return "—"
    return f"{float(row['choice_ms_median']):.0f} / {float(row['choice_ms_p95']):.0f}"


def cli_table(rows: list[dict]) -> str:
    """``benchmarks/bench_cli.py`` rows: one per command, medians of fresh processes."""
    lines = ["| command | wall s (median) | CPU s (median) | target | runs |", "|---|---|---|---|---|"]
    for r in rows:
        target = f"≤ {float(r['target_s']):g} s" if r["target_s"] else "—"
        lines.append(f"| `{r['command']}` | {float(r['wall_s_median']):.2f} | {float(r['cpu_s_median']):.2f} | "
                     f"{target} | {r['runs']} |")
    return "\n".join(lines)


def eta_table(rows: list[dict]) -> str:
    """``benchmarks/bench_eta.py`` rows: each estimator's ETA at a share of the mission's wall time, and
    as a share of the time that was left."""
    def cell(value, left):
        return "—" if value == "" else f"{float(value):.0f} ({float(value) / left:.2f})"
    lines = ["ETA, s (as a share of the time left):", "",
             "| at | elapsed s | completion | left s | bar's ETA (decline curve) | pace since the start | "
             "pace of the last third |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        left = float(r["remaining_s"])
        lines.append(f"| {100 * float(r['share_of_wall']):.0f} % of the wall time | {float(r['elapsed_s']):.0f} | "
                     f"{float(r['completion']):.3f} | {left:.0f} | {cell(r['eta_s'], left)} | "
                     f"{cell(r['mean_pace_eta_s'], left)} | {cell(r['last_third_pace_eta_s'], left)} |")
    return "\n".join(lines)


def selection_table(rows: list[dict]) -> str:
    """``benchmarks/bench_selection.py`` rows: one per world and commit, as measured."""
    lines = ["| world | robots | commit | selections | wall ms (median / p95) | CPU ms (median / p95) | "
             "same choices |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['world']} | {r['robots']} | `{r['commit']}` | {r['selections']} | "
                     f"{float(r['wall_ms_median']):.0f} / {float(r['wall_ms_p95']):.0f} | "
                     f"{float(r['cpu_ms_median']):.0f} / {float(r['cpu_ms_p95']):.0f} | {r['same_choices'] or '—'} |")
    return "\n".join(lines)


def planning_table(rows: list[dict]) -> str:
    """``benchmarks/bench_planning.py`` rows: one per map and query."""
    lines = ["| map | cells | query | runs | ms (median, min-max) | cells settled | path found |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['map']} | {int(r['cells']):,} of {float(r['cell_m']):g} m | {r['query']} | {r['runs']} | "
                     f"{float(r['ms_median']):.2f} ({float(r['ms_min']):.2f}-{float(r['ms_max']):.2f}) | "
                     f"{100 * float(r['settled_share']):.1f} % | {'yes' if r['found'] == 'True' else 'no'} |")
    return "\n".join(lines)


def table(rows: list[dict], paired: list[dict], meta: dict) -> str:
    sys.path.insert(0, str(HERE))
    try:
        import bench_cooperation
        import bench_coordination
        import bench_evidence
        import bench_navigation
        import bench_reachable
        import bench_scale  # noqa: F401  (scale_table pools a cell's rounds with it)
        import bench_tail
    finally:
        sys.path.remove(str(HERE))
    which = kind(rows)
    if which == "cooperation":
        return bench_cooperation.table(rows + paired)
    if which == "coordination":
        return bench_coordination.tables(rows + paired, float(meta.get("fraction", 0.7)))
    if which == "navigation":
        return bench_navigation.table(rows + paired)
    if which == "tail":
        return bench_tail.table(rows + paired)
    if which == "evidence":
        return bench_evidence.table(rows + paired)
    if which == "scale":
        return scale_table(rows + paired)
    if which == "cli":
        return cli_table(rows + paired)
    if which == "eta":
        return eta_table(rows + paired)
    if which == "selection":
        return selection_table(rows + paired)
    if which == "planning":
        return planning_table(rows + paired)
    if which == "reachable":
        return bench_reachable.table(rows + paired)
    return compare_tables(rows + paired)


def render_page(csv_path: Path) -> str:
    """One page: heading, what produced the CSV, its table."""
    meta = sidecar(csv_path)
    rows = read_rows(csv_path)
    paired = []
    for name in meta.get("pair_with", []):
        other = csv_path.parent / name
        if not other.exists():
            raise ValueError(f"{csv_path.with_suffix('.meta.json')}: pair_with names {name}, which does not exist")
        paired += read_rows(other)
    shown = provenance(rows, meta)
    log = csv_path.with_suffix(".log")
    facts = [("command", shown["command"]), ("commit", shown["commit"]), ("package versions", shown["versions"]),
             ("rows", f"{len(rows)} runs in `benchmarks/results/{csv_path.name}`"
              + (f" (log `{log.name}`)" if log.exists() else ""))]
    if meta.get("pair_with"):
        facts.append(("paired with", ", ".join(f"[{n}]({Path(n).stem}.md)" for n in meta["pair_with"])))
    lines = [f"# {meta.get('title', csv_path.stem)}", "",
             f"<!-- generated by benchmarks/render_results.py from benchmarks/results/{csv_path.name}: "
             "edit the CSV or its .meta.json and re-render -->", "",
             "| | |", "|---|---|", *(f"| {k} | {v} |" for k, v in facts), ""]
    if meta.get("notes"):
        lines += [meta["notes"], ""]
    lines += [table(rows, paired, meta), ""]
    return "\n".join(lines)


def render_all(results: Path = RESULTS) -> dict[str, str | bytes]:
    """Every page by file name: one per CSV, the index, and the pictures beside the CSVs."""
    pages: dict[str, str | bytes] = {}
    index = ["# Results", "",
             "Every table here is rendered from the CSVs in `benchmarks/results/` by "
             "`benchmarks/render_results.py`; the test suite fails when a page no longer matches its CSV.", "",
             "| page | command | commit |", "|---|---|---|"]
    for csv_path in sorted(results.glob("*.csv")):
        meta = sidecar(csv_path)
        pages[f"{csv_path.stem}.md"] = render_page(csv_path)
        shown = provenance(read_rows(csv_path), meta)
        index.append(f"| [{meta.get('title', csv_path.stem)}]({csv_path.stem}.md) | {shown['command']} | "
                     f"{shown['commit']} |")
    for picture in sorted(results.glob("*.png")):
        pages[picture.name] = picture.read_bytes()
        index += ["", f"![{picture.stem}]({picture.name})"]
    pages["index.md"] = "\n".join(index) + "\n"
    return pages


def differences(pages: dict[str, str | bytes], out: Path) -> list[str]:
    """Names of the pages that are missing from ``out``, differ there, or are there but no longer rendered."""
    changed = [name for name, content in pages.items()
               if not (out / name).exists()
               or (out / name).read_bytes() != (content if isinstance(content, bytes) else content.encode())]
    stale = [p.name for p in out.glob("*") if p.is_file() and p.name not in pages] if out.is_dir() else []
    return sorted(changed + stale)


def write(pages: dict[str, str | bytes], out: Path) -> None:
    """Replace ``out`` with the pages (staged beside it, then renamed)."""
    staging = out.with_name(f".{out.name}.partial")
    shutil.rmtree(staging, ignore_errors=True)
    staging.mkdir(parents=True)
    for name, content in pages.items():
        (staging / name).write_bytes(content if isinstance(content, bytes) else content.encode())
    if out.exists():
        shutil.rmtree(out)
    staging.rename(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results", type=Path, default=RESULTS)
    ap.add_argument("--out", type=Path, default=PAGES)
    ap.add_argument("--check", action="store_true", help="write nothing; exit 1 when a page is out of date")
    a = ap.parse_args()
    pages = render_all(a.results)
    if a.check:
        stale = differences(pages, a.out)
        if stale:
            sys.exit(f"out of date in {a.out}: {', '.join(stale)} (run benchmarks/render_results.py)")
        return
    write(pages, a.out)
    print(f"{len(pages)} files in {a.out}")


if __name__ == "__main__":
    main()
