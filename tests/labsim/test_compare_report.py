"""What `entromap compare` prints and draws, from sweep rows and records made here (no missions)."""
import numpy as np
import pytest

from labsim.experiments.report import (CURVES_PER_PANEL, PAPER_TEAM_PERCENT, entropy_facets, strategy_bands,
                                       summary_table, table_rows)
from labsim.experiments.sweep import RUN_WALL_S, default_grid, estimate, plan
from labsim.mission.config import DEFAULT_STRATEGY, MissionConfig

LONG = ["information-rate-uncoordinated", "coordinated-occlusion-aware", "coordinated", "uncoordinated"]


def rows(world: str, seeds: int = 2):
    rng = np.random.default_rng(1)
    out = []
    for strategy in LONG:
        for n in (1, 2):
            for seed in range(seeds):
                out.append({"strategy": strategy, "robots": n, "seed": seed, "status": "ok", "world": world,
                            "time_to_0.5_s": float(rng.uniform(300, 1500)) / n, "mission_time_s": 1000.0,
                            "observed_free_share": float(rng.uniform(0.9, 1)),
                            "occupied_precision": 0.99, "occupied_recall": float(rng.uniform(0.8, 0.99))})
    return out


def test_the_table_fits_100_columns_with_full_names_in_fixed_point():
    table = summary_table(rows("lab"), 0.5)
    lines = table.splitlines()
    assert max(map(len, lines)) <= 100, max(map(len, lines))
    assert sum(line.startswith("information-rate-uncoordinated ") for line in lines) == 3   # 2 sizes + team row
    assert "coordinated-occlusion-aware " in table
    assert "e+" not in table and " ± " in table
    assert "compare_table.csv" in table


def test_the_papers_figures_only_beside_its_own_setting():
    lab = summary_table(rows("lab"), 0.5)
    for strategy, figure in PAPER_TEAM_PERCENT.items():
        line = next(x for x in lab.splitlines() if x.startswith(f"{strategy} ") and x.split()[1:3] == ["2", "2"])
        assert line.split()[-1] == f"{figure:.1f}"
    box = summary_table(rows("box"), 0.5)
    assert "paper" not in box and "62.4" not in box


def test_the_wide_table_has_every_metric_per_configuration():
    wide = table_rows(rows("lab", seeds=3), [0.5])
    assert len(wide) == 2 * len(LONG)
    first = wide[0]
    assert first["runs"] == 3 and first["ok"] == 3 and first["occupied_precision_mean"] == pytest.approx(0.99)
    assert first["occupied_precision_n"] == 3 and "time_to_0.5_s_ci95" in first


def test_entropy_png_has_at_most_eight_curves_a_panel(tmp_path):
    names = [f"s{i}" for i in range(19)]
    bands = strategy_bands(names)
    assert [len(b) for b in bands] == [8, 8, 3] and sum(bands, []) == names
    assert CURVES_PER_PANEL == 8
    records = [{"strategy": s, "robots": n, "seed": 0, "status": "ok",
                "entropy": [[0.0, 100.0], [50.0, 60.0 + i], [100.0, 40.0]]}
               for i, s in enumerate(names[:9]) for n in (1, 2)]
    entropy_facets(records, tmp_path / "entropy.png")
    assert (tmp_path / "entropy.png").read_bytes()[:4] == b"\x89PNG"


def test_the_default_grid_takes_minutes_and_full_is_one_option_away(tmp_path):
    quick, full = default_grid(), default_grid(full=True)
    assert quick.strategies[:2] == (DEFAULT_STRATEGY, f"{DEFAULT_STRATEGY}-uncoordinated")
    assert {"coordinated", "uncoordinated"} <= set(quick.strategies) and quick.robots == (1, 2)
    assert quick.runs == 24 and full.runs == len(full.strategies) * 3 * 10 and full.robots == (1, 2, 4)
    runs = plan(MissionConfig(world="box", sensor="raycast"), quick.strategies, quick.robots, quick.seeds)
    todo, wall_s, source = estimate(runs, tmp_path / "c", workers=2)
    assert todo == 24 and wall_s == pytest.approx(24 * RUN_WALL_S["raycast"] / 2) and "typical" in source


def test_a_sweep_of_a_larger_world_is_estimated_to_take_longer_before_any_run_has_finished(tmp_path):
    """Before a run finishes, a world's estimate grows with its floor: the floor (16 x 10 m) holds
    about nine labs, and its missions take about nine times as long."""
    def wall(world):
        runs = plan(MissionConfig(world=world, sensor="raycast"), ("information-rate",), (2,), 2)
        return estimate(runs, tmp_path / world, workers=2)[1]
    assert wall("floor") == pytest.approx(wall("lab") * 16 * 10 / (4.1 * 4.4))
