import pytest
from benchmark_modules import load_benchmark

bs = load_benchmark("bench_scale")
render_results = load_benchmark("render_results")


def _row(robots: int, wall: float, round_: int) -> dict:
    row = {k: 1 for k in bs.MEASURES}
    return {**row, "world": "lab", "robots": robots, "deploy": "starts", "sim_s": 120.0, "voxel_size_m": 0.1,
            "wall_per_sim_s": wall, "peak_rss_mb": 300 + wall, "stop_reason": "time_limit", "round": round_}


def test_a_cells_rounds_pool_by_their_median_and_the_page_says_how_many(tmp_path):
    rows = [_row(1, 0.004, 0), _row(1, 0.009, 1), _row(1, 0.005, 2), _row(2, 0.010, 0)]
    pooled = {int(r["robots"]): r for r in bs.cell_medians(rows)}
    assert set(pooled) == {1, 2}
    assert pooled[1]["wall_per_sim_s"] == pytest.approx(0.005) and pooled[2]["wall_per_sim_s"] == pytest.approx(0.010)
    assert pooled[1]["peak_rss_mb"] == pytest.approx(300.005)
    path = tmp_path / "scale.csv"
    bs.write_rows(path, rows)
    assert render_results.kind(render_results.read_rows(path)) == "scale"
    table = render_results.scale_table(render_results.read_rows(path))
    assert "| lab | 1 | 3 | 1 | 1 | 300 | 0.005 |" in table and "| lab | 2 | 1 | 1 | 1 | 300 | 0.01 |" in table


def test_the_fit_of_a_line_through_the_medians_is_its_slope():
    rows = [_row(n, 0.004 * n ** 1.5, 0) for n in (1, 2, 4, 8)] + [_row(8, 1.0, 1), _row(8, 0.004 * 8 ** 1.5, 2)]
    pooled = sorted(bs.cell_medians(rows), key=lambda r: int(r["robots"]))
    assert bs.fit_exponent([r["robots"] for r in pooled], [r["wall_per_sim_s"] for r in pooled]) == pytest.approx(1.5)
