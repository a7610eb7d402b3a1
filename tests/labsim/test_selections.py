"""`entromap mission --trace`: selections.csv, a row per viewpoint selection, on real missions."""
import csv
import json
import math
import tomllib

import numpy as np
import pytest
from click.testing import CliRunner

from cli.main import main
from entromap.explore.trace import BASELINE, EQ33, FRONTIER, NO_PATH, NOTHING, SELECTION_COLUMNS
from labsim.mission.checkpoint import CHECKPOINT
from labsim.mission.config import MissionConfig
from labsim.mission.runner import WALL_CLOCK_FIELDS, MissionRunner

TERMS = ("gradient", "lambda", "rho", "eta", "cost")
MAX_TIME = "60"


@pytest.fixture(scope="module", params=["coordinated", "uncoordinated", "coverage"])
def traced(request, tmp_path_factory):
    """A short ray-cast lab mission of two robots run with --trace: (folder, rows, summary, κ)."""
    out = tmp_path_factory.mktemp("trace") / "run"
    result = CliRunner().invoke(main, ["mission", "--sensor", "raycast", "--max-time", MAX_TIME, "--quiet",
                                       "--strategy", request.param, "--out", str(out), "--trace"])
    assert result.exit_code == 0, result.output
    with open(out / "selections.csv", newline="") as fh:
        reader = csv.reader(fh)
        header, rows = next(reader), [dict(zip(SELECTION_COLUMNS, r)) for r in reader]
    kappa = tomllib.loads((out / "config.toml").read_text())["explore"]["kappa"]
    return out, header, rows, json.loads((out / "summary.json").read_text()), kappa


def _f(row, name):
    return float(row[name]) if row[name] != "" else None


@pytest.mark.slow
def test_one_row_per_selection_with_the_header(traced):
    out, header, rows, summary, _ = traced
    cfg = MissionConfig()
    assert header == list(SELECTION_COLUMNS)
    for robot in range(summary["robots"]):
        mine = [r for r in rows if r["robot"] == str(robot)]
        times = [float(r["time_s"]) for r in mine]
        # a cycle begun before the time limit selects after its acquisition
        assert times == sorted(times) and 0 < times[0] and times[-1] <= float(MAX_TIME) + cfg.acquisition_time_s
        # every viewpoint the robot went to is a selection with a chosen candidate and a path
        assert sum(r["reason"] == "" for r in mine) == summary["viewpoints"][str(robot)] > 0
        assert all(r["reason"] in ("", NOTHING, NO_PATH) for r in mine)
        if str(robot) in summary["done_at_s"]:               # it ended done: its last selection was empty
            assert mine[-1]["reason"] != ""
    assert {r["strategy"] for r in rows} == {summary["strategy"]}


@pytest.mark.slow
def test_values_are_finite_where_a_candidate_was_chosen(traced):
    _, _, rows, summary, _ = traced
    eq33 = summary["strategy"] in ("coordinated", "uncoordinated")
    for r in rows:
        if r["reason"] == NOTHING:
            assert r["source"] == "" and r["utility"] == "" and r["candidate_x"] == "" and r["runner_up_utility"] == ""
            continue
        assert r["source"] in ((EQ33, FRONTIER) if eq33 else (BASELINE, FRONTIER))
        names = ["candidate_x", "candidate_y", "candidate_z", "candidate_yaw", "utility", "rho", "cost"]
        names += ["gradient"] if r["source"] != BASELINE else []
        coverage = summary["strategy"] == "coverage" and r["source"] == BASELINE    # eq. (33) with coverage
        names += ["lambda", "eta"] if r["source"] == EQ33 or coverage else []
        assert all(math.isfinite(_f(r, n)) for n in names), r
        assert 0 <= _f(r, "rho") <= 1 and _f(r, "cost") >= 0
        if r["source"] == FRONTIER:
            assert r["lambda"] == r["eta"] == "" and "fallback=1.0" in r["other_terms"]


@pytest.mark.slow
def test_the_chosen_beats_its_runner_up_and_the_terms_give_its_utility(traced):
    _, _, rows, summary, kappa = traced
    chosen = [r for r in rows if r["utility"] != ""]
    with_runner_up = [r for r in chosen if r["runner_up_utility"] != ""]
    assert with_runner_up
    for r in with_runner_up:
        assert math.isfinite(_f(r, "runner_up_utility")) and _f(r, "utility") >= _f(r, "runner_up_utility")
    own = [r for r in chosen if r["source"] == EQ33]
    if summary["strategy"] == "coverage":
        assert not own
        return
    assert own, "no eq. (33) selection in the mission"
    for r in own:
        g, lam, rho, eta, cost = (_f(r, n) for n in TERMS)
        assert _f(r, "utility") == pytest.approx(g * lam * rho * eta - kappa * cost, rel=1e-12, abs=1e-15)
        if summary["strategy"] == "uncoordinated":
            assert lam == eta == 1.0
        else:
            assert 0 < lam <= 1 and 0 < eta <= 1


@pytest.mark.slow
def test_tracing_changes_nothing_in_the_mission(traced):
    _, _, _, summary, _ = traced
    if summary["strategy"] != "coordinated":
        pytest.skip("one strategy is enough")
    cfg = MissionConfig(sensor="raycast", max_time_s=float(MAX_TIME), strategy=summary["strategy"])
    untraced = json.loads(json.dumps(MissionRunner(cfg).run().summary))
    for s in (summary, untraced):
        for key in WALL_CLOCK_FIELDS:
            s.pop(key)
    assert untraced == summary


@pytest.mark.slow
def test_summary_gives_bytes_per_robot_per_simulated_minute(traced):
    _, _, _, s, _ = traced
    rate, minutes = s["message_rate"], s["mission_time_s"] / 60.0
    sent = [k for robot in s["messages"].values() for k in robot.values()]
    assert rate["bytes_per_robot_per_min"] == pytest.approx(sum(k["bytes"] for k in sent) / s["robots"] / minutes)
    assert rate["messages_per_robot_per_min"] == pytest.approx(sum(k["count"] for k in sent) / s["robots"] / minutes)
    for kind in ("viewpoint", "measurements"):
        total = sum(robot[kind]["bytes"] for robot in s["messages"].values())
        assert rate[kind]["bytes_per_robot_per_min"] == pytest.approx(total / s["robots"] / minutes) and total > 0


@pytest.mark.slow
def test_a_resumed_traced_mission_keeps_every_selection(tmp_path):
    cfg = MissionConfig(sensor="raycast", max_time_s=75.0, checkpoint_interval_s=60.0)
    out = tmp_path / "run"
    whole = MissionRunner(cfg, out_dir=out, trace=True).run()          # leaves its last checkpoint in `out`
    assert (out / CHECKPOINT).exists() and len(whole.selections) > 10
    resumed = MissionRunner.resume(out).run()
    assert json.loads(json.dumps(resumed.selections)) == json.loads(json.dumps(whole.selections))
    assert MissionRunner(MissionConfig(sensor="raycast", max_time_s=3.0, checkpoint_interval_s=0)).run().selections \
        is None


@pytest.mark.slow
def test_a_mission_with_no_selection_writes_the_header_alone(tmp_path):
    (tmp_path / "c.toml").write_text("[[faults]]\nrobot = 0\nfail_at_s = 0.0\n[[faults]]\nrobot = 1\nfail_at_s = 0.0\n")
    out = tmp_path / "run"
    result = CliRunner().invoke(main, ["mission", "--world", "box", "--sensor", "raycast", "--max-time", "20",
                                       "--quiet", "--config", str(tmp_path / "c.toml"), "--out", str(out), "--trace"])
    assert result.exit_code == 0, result.output
    assert (out / "selections.csv").read_text().splitlines() == [",".join(SELECTION_COLUMNS)]


def test_trace_into_an_unwritable_folder_is_a_one_line_error(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = CliRunner().invoke(main, ["mission", "--world", "box", "--sensor", "raycast", "--max-time", "20",
                                       "--quiet", "--trace", "--out", "/proc/entromap-trace"])
    assert result.exit_code == 1 and isinstance(result.exception, SystemExit), result.output
    assert "cannot write into /proc" in result.output and "Traceback" not in result.output
    assert list(tmp_path.iterdir()) == []


def test_trace_is_not_an_option_of_resume_and_help_names_the_file(tmp_path):
    result = CliRunner().invoke(main, ["mission", "--resume", str(tmp_path), "--trace"])
    assert result.exit_code == 2 and "drop --trace" in result.output
    result = CliRunner().invoke(main, ["mission", "--help"])
    assert "--trace" in result.output and "selections.csv" in result.output


@pytest.mark.slow
def test_rows_carry_the_choice_without_teammates_and_the_terms_that_changed_it(traced):
    _, _, rows, summary, _ = traced
    compared = [r for r in rows if r["coordination_changed"] != ""]
    assert compared and all(r["reason"] == "" for r in compared)     # every choice made knowing a teammate
    for r in compared:
        here = np.array([_f(r, f"candidate_{c}") for c in "xyz"])
        moved = r["alone_x"] == ""                                  # alone, it chose nothing
        if not moved:
            alone = np.array([_f(r, f"alone_{c}") for c in "xyz"])
            moved = not np.all(np.abs(here - alone) <= 0.05) or \
                abs(math.remainder(_f(r, "candidate_yaw") - _f(r, "alone_yaw"), 2 * math.pi)) > math.pi / 72
        assert (r["coordination_changed"] == "True") == moved
        terms = set(filter(None, r["changed_by"].split(";")))
        assert terms <= {"lambda", "eta", "rho"} and (not terms or r["coordination_changed"] == "True")
        if summary["strategy"] == "uncoordinated":                # blind to the teammates' views
            assert not terms & {"lambda", "eta"}
