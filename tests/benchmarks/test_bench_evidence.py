"""bench_evidence: a mission's row of the results CSV, read back into the results page's table."""
from __future__ import annotations

import csv

import pytest
from benchmark_modules import load_benchmark

be = load_benchmark("bench_evidence")


def test_entropy_at_an_instant_is_the_last_row_reached_by_then():
    rows = [(0.0, 100.0), (10.0, 80.0), (20.0, 50.0)]
    assert be.entropy_at(rows, 100.0, (0.0, 15.0, 20.0, 99.0)) == [1.0, 0.8, 0.5, 0.5]


@pytest.mark.slow
def test_a_short_mission_is_a_csv_row_the_table_reads_back(tmp_path):
    run = be.run_one(("per-ray", 0, 12.0, 0.05, None, 300, 0.02, True))
    assert run["count_cap"] == 300 and run["kappa"] == be.KAPPA_FOR_MODE["per-ray"] and run["floor"] == 0.02
    path = tmp_path / "evidence.csv"
    be.append_row(path, be.csv_row(run, 12.0, "abc1234"))
    be.append_row(path, be.csv_row({**run, "seed": 1, "fractions": [1.0, 0.5, 0.5, 0.5, 0.5]}, 12.0, "abc1234"))
    rows = list(csv.DictReader(open(path, newline="")))
    assert [r["seed"] for r in rows] == ["0", "1"] and set(rows[0]) == set(be.COLUMNS)
    first = float(rows[0]["h_149"])
    assert 0 < first < 1 and first == pytest.approx(run["fractions"][0], abs=1e-4)
    table = be.table(rows).splitlines()
    assert table[2].startswith("| the paper (Fig. 6) | | | | | | 0.886 |")
    mean = (first + 1.0) / 2
    assert table[3].startswith(f"| per-ray | 300 | 0.025 | 0.02 | on | 2 | {mean:.3f} ± ")
