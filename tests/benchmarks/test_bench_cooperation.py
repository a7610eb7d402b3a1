"""bench_cooperation's cells, pairs and rows, on records made up for the purpose."""
from __future__ import annotations


import pytest
from benchmark_modules import load_benchmark

bc = load_benchmark("bench_cooperation")
render_results = load_benchmark("render_results")


def _record(strategy, seed, t99, half=None, idle=0.0):
    return {"strategy": strategy, "seed": seed, "status": "ok", "summary": {
        "time_to_0.99_reachable_free_observed_s": t99, "time_to_entropy_fraction_s": {"0.5": half},
        "redundant_entropy_bits": 1000.0, "message_rate": {"bytes_per_robot_per_min": 2000.0},
        "radio": {"delivery_ratio": 0.9}, "idle_s": {"0": idle, "1": 0.0}, "mission_time_s": t99 or 1800.0,
        "versions": {"numpy": "2"}}}


def test_cells_and_pairs_follow_the_issue():
    names = [c.name for c in bc.issue_cells()]
    assert names[:2] == ["lab-entrance-ideal-2r", "lab-entrance-ideal-4r"]
    assert {"floor-entrance-ideal-16r", "offices-entrance-indoor-4r", "lab-starts-ideal-4r"} <= set(names)
    assert bc.parse_pairs("coordinated,information-rate:information-rate-uncoordinated") == [
        ("coordinated", "uncoordinated"), ("information-rate", "information-rate-uncoordinated")]
    with pytest.raises(SystemExit, match="unknown strategy"):
        bc.parse_pairs("information-rate:nope")
    with pytest.raises(SystemExit, match="match no cell"):
        bc.select_cells("moon-*", bc.issue_cells())
    assert [c.name for c in bc.select_cells("*-indoor-*", bc.issue_cells())] == [
        "lab-entrance-indoor-4r", "offices-entrance-indoor-4r", "floor-entrance-indoor-8r"]


def test_a_row_pairs_by_seed_and_shares_against_one_robot_running_the_twin():
    cell, pair = bc.Cell("lab", 2, 3), ("information-rate", "information-rate-uncoordinated")
    runs = {(s, sd): _record(s, sd, t, half=h, idle=i) for s, times in
            (("information-rate", ((80.0, 50.0, 8.0), (90.0, None, 0.0), (100.0, None, 0.0))),
             ("information-rate-uncoordinated", ((100.0, 60.0, 0.0), (100.0, None, 0.0), (100.0, None, 0.0))))
            for sd, (t, h, i) in enumerate(times)}
    single = {("information-rate-uncoordinated", sd): _record("information-rate-uncoordinated", sd, 200.0, half=100.0)
              for sd in range(3)}
    row = bc.analyse(cell, pair, runs, single)
    assert (row["seeds"], row["wins"], row["losses"], row["ties"]) == (3, 2, 0, 1)
    assert row["time_99_coordinated_s"] == pytest.approx(90.0) and row["sooner_99_percent"] > 0
    assert row["share_99_coordinated_percent"] == pytest.approx(45.0)
    assert (row["reached_half_coordinated"], row["share_half_twin_percent"], row["share_half_twin_n"]) == (1, 60.0, 1)
    assert row["idle_share_max_coordinated"] == pytest.approx(0.1)
    assert bc.analyse(cell, ("coordinated", "uncoordinated"), runs, single) is None


def test_the_csv_renders_as_a_cooperation_page(tmp_path):
    cell, pair = bc.Cell("lab", 2, 2), ("information-rate", "information-rate-uncoordinated")
    runs = {(s, sd): _record(s, sd, t) for s, ts in (("information-rate", (80.0, 85.0)),
                                                     ("information-rate-uncoordinated", (100.0, 100.0)))
            for sd, t in enumerate(ts)}
    path = tmp_path / "cooperation.csv"
    bc.write_csv([bc.analyse(cell, pair, runs, {})], path)
    rows = render_results.read_rows(path)
    assert render_results.kind(rows) == "cooperation"
    page = render_results.render_page(path)
    assert "| lab | 2 | entrance | ideal | information-rate / information-rate-uncoordinated | 2 | 82.5 / 100.0 |" in page


def test_a_radio_or_deployment_cell_is_paired_with_the_entrance_ideal_one():
    cell = bc.Cell("lab", 4, 2, radio="indoor")
    assert cell.baseline == bc.Cell("lab", 4, 2) and bc.Cell("lab", 4, 2).baseline is None
    pair = ("information-rate", "information-rate-uncoordinated")
    runs = {(s, sd): _record(s, sd, 110.0) for s in pair for sd in range(2)}
    baseline = {(s, sd): _record(s, sd, 100.0) for s in pair for sd in range(2)}
    row = bc.analyse(cell, pair, runs, {}, baseline)
    assert row["vs_baseline_coordinated"] == pytest.approx(1.1) and row["vs_baseline_twin_n"] == 2
    assert bc.analyse(bc.Cell("lab", 4, 2), pair, runs, {})["vs_baseline_twin_n"] is None
    assert "| lab | 4 | entrance | indoor | information-rate | 2 | 2 of 2 | 1.100 (1.100–1.100) |" in bc.table([row])
