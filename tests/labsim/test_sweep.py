"""A tiny sweep through the process pool and through a local Ray instance."""
import csv
import json

import pytest
from click.testing import CliRunner

from cli.main import main
from labsim.experiments.report import flatten, summary_table, team_percent
from labsim.experiments.sweep import RunKey, plan, run_sweep
from labsim.mission.config import MissionConfig
from labsim.mission.interrupt import ARMED_LINE
from labsim.mission.runner import WALL_CLOCK_FIELDS

pytestmark = pytest.mark.slow     # whole missions

BASE = MissionConfig(sensor="raycast", max_time_s=300.0, stop_entropy_fraction=0.88)


def strip(records):
    out = []
    for r in records:
        r = json.loads(json.dumps(r))
        for key in WALL_CLOCK_FIELDS:
            r.get("summary", {}).pop(key, None)
        out.append(r)
    return out


@pytest.fixture(scope="module")
def pool_records(tmp_path_factory):
    runs = plan(BASE, ["coordinated"], [1, 2], 2)
    return strip(run_sweep(runs, tmp_path_factory.mktemp("pool"), workers=2))


def test_pool_sweep_runs_every_combination(pool_records):
    keys = [(r["strategy"], r["robots"], r["seed"]) for r in pool_records]
    assert keys == [("coordinated", 1, 0), ("coordinated", 1, 1), ("coordinated", 2, 0), ("coordinated", 2, 1)]
    assert all(r["status"] == "ok" for r in pool_records)
    rows = [flatten(r, [0.9, 0.85]) for r in pool_records]
    assert all(r["time_to_0.9_s"] for r in rows)
    table = summary_table(rows, 0.9)
    assert "coordinated" in table and "% of one robot" in table
    assert team_percent(rows, 0.9)[("coordinated", 2)][2] == 2


def test_serial_and_pool_give_the_same_results(pool_records, tmp_path):
    runs = plan(BASE, ["coordinated"], [1, 2], 2)
    assert strip(run_sweep(runs, tmp_path, workers=1)) == pool_records


@pytest.mark.slow
def test_ray_gives_the_same_results(pool_records, tmp_path):
    pytest.importorskip("ray")
    runs = plan(BASE, ["coordinated"], [1, 2], 2)
    assert strip(run_sweep(runs, tmp_path, ray_address="local")) == pool_records


def test_failed_run_is_recorded_and_the_sweep_goes_on(tmp_path):
    good = plan(BASE, ["coordinated"], [1], 1)
    bad = [(RunKey("coordinated", 1, 99), {**good[0][1], "world": str(tmp_path / "missing.toml")})]
    records = run_sweep(bad + good, tmp_path, workers=1)
    assert records[0]["status"] == "failed" and "missing.toml" in records[0]["error"]
    assert records[1]["status"] == "ok"


def test_resumed_sweep_skips_finished_runs(tmp_path):
    runs = plan(BASE, ["coordinated"], [1], 2)
    run_sweep(runs[:1], tmp_path, workers=1)
    ran = []
    run_sweep(runs, tmp_path, workers=1, on_record=lambda key, rec: ran.append(key.name))
    assert ran == ["coordinated-1r-s1"]
    assert sorted(p.name for p in (tmp_path / "runs").iterdir()) == ["coordinated-1r-s0.json", "coordinated-1r-s1.json"]


@pytest.mark.parametrize("args, message", [
    (["--strategies", "coordinated,random"], "unknown strategy random"),
    (["--seeds", "0"], "Invalid value for '--seeds'"),
    (["--robots", "1,x"], "comma-separated integers"),
    (["--robots", "0"], "team sizes must be >= 1"),
])
def test_bad_compare_options_give_a_one_line_error(tmp_path, args, message):
    result = CliRunner().invoke(main, ["compare", "--out", str(tmp_path / "c"), *args])
    assert result.exit_code == 2
    assert message in result.output
    assert not (tmp_path / "c").exists()


def test_compare_command_writes_tables_and_plots(tmp_path):
    out = tmp_path / "c"
    result = CliRunner().invoke(main, ["compare", "--robots", "1,2", "--strategies", "coordinated,uncoordinated",
                                       "--seeds", "1", "--max-time", "300", "--fraction", "0.9", "--workers", "2",
                                       "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert "paper §VI-A (%)" in result.output          # the lab, two robots: the paper's own setting
    team = [line.split() for line in result.output.split("paper §VI-A (%)")[1].splitlines()[1:] if line.strip()]
    assert {w[0]: w[-1] for w in team if w[1] == "2"} == {"coordinated": "62.4", "uncoordinated": "72.1"}
    for name in ("compare.json", "compare.csv", "entropy.png", "time_to_fraction.png", "speedup.png"):
        assert (out / name).exists(), name
    header = (out / "compare.csv").read_text().splitlines()[0].split(",")
    for col in ("strategy", "robots", "seed", "time_to_0.3_s", "time_to_0.9_s", "overlap_rate", "workload_cv",
                "occupied_precision", "path_length_mean_m", "bytes", "wall_time_s", "versions"):
        assert col in header, col
    with open(out / "compare.csv", newline="") as fh:
        assert all("numpy==" in row["versions"] for row in csv.DictReader(fh))
    doc = json.loads((out / "compare.json").read_text())
    assert len(doc["runs"]) == 4 and doc["fraction"] == 0.9


# -- no silently wrong sweeps ---------------------------------------------------------------------------------

SHORT = MissionConfig(world="box", sensor="raycast", max_time_s=10.0)
SHORT_ARGS = ["--world", "box", "--sensor", "raycast", "--max-time", "10", "--robots", "1",
              "--strategies", "coordinated", "--seeds", "1", "--workers", "1"]


@pytest.fixture(scope="module")
def short_store(tmp_path_factory):
    """A sweep folder holding one real finished run of SHORT (returns its folder and record)."""
    out = tmp_path_factory.mktemp("short")
    (record,) = run_sweep(plan(SHORT, ["coordinated"], [1], 1), out, workers=1)
    assert record["status"] == "ok"
    return out, record


def copy_store(short_store, dst):
    import shutil

    shutil.copytree(short_store[0], dst)
    return dst


@pytest.mark.slow
def test_stored_run_carries_the_hash_of_its_whole_configuration(short_store):
    from labsim.experiments.sweep import config_hash

    _, record = short_store
    (key, cfg), = plan(SHORT, ["coordinated"], [1], 1)
    assert record["config"] == cfg and record["config_hash"] == config_hash(cfg)
    assert config_hash({**cfg, "voxel_size_m": 0.2}) != record["config_hash"]


@pytest.mark.slow
@pytest.mark.parametrize("change", [{"max_time_s": 20.0}, {"voxel_size_m": 0.2}, {"world": "lab"},
                                    {"bins": 64}], ids=lambda c: next(iter(c)))
def test_folder_made_with_other_settings_is_refused_unless_forced(short_store, tmp_path, change):
    out = copy_store(short_store, tmp_path / "c")
    runs = plan(SHORT.with_options(**change), ["coordinated"], [1], 1)
    ran = []
    with pytest.raises(ValueError, match=f"holds runs made with other settings .*{next(iter(change))}"):
        run_sweep(runs, out, workers=1, on_record=lambda key, rec: ran.append(key))
    assert ran == []
    if "world" in change:
        return      # rerunning a lab mission is not needed to show --force
    (record,) = run_sweep(runs, out, workers=1, force=True, on_record=lambda key, rec: ran.append(key))
    assert ran == [runs[0][0]] and record["config"] == runs[0][1]
    assert json.loads((out / "runs" / "coordinated-1r-s0.json").read_text())["config"] == runs[0][1]


def test_failed_runs_are_retried_on_rerun(tmp_path):
    (_, cfg), = plan(SHORT, ["coordinated"], [1], 1)
    bad = [(RunKey("coordinated", 1, 0), {**cfg, "world": str(tmp_path / "missing.toml")})]
    ran = []
    for _ in range(2):
        (record,) = run_sweep(bad, tmp_path / "c", workers=1, on_record=lambda key, rec: ran.append(rec["status"]))
        assert record["status"] == "failed"
    assert ran == ["failed", "failed"]


def test_team_size_without_start_poses_fails_the_compare(tmp_path):
    result = CliRunner().invoke(main, ["compare", *SHORT_ARGS[:6], "--robots", "9", "--strategies", "coordinated",
                                       "--seeds", "1", "--out", str(tmp_path / "c")])
    assert result.exit_code == 1 and isinstance(result.exception, SystemExit)
    assert "robots = 9, but world 'box'" in result.output and "runs ok" not in result.output
    assert not (tmp_path / "c").exists()


DAMAGED_RUNS = {"truncated": '{"strategy": "coordinated", "robots": 1, "se', "empty": "", "object": "{}",
                "list": "[1, 2]", "directory": None}


@pytest.mark.parametrize("case", sorted(DAMAGED_RUNS))
def test_compare_with_a_damaged_run_file_gives_a_one_line_error(tmp_path, case):
    store = tmp_path / "c" / "runs"
    store.mkdir(parents=True)
    path = store / "coordinated-1r-s0.json"
    if DAMAGED_RUNS[case] is None:
        path.mkdir()
    else:
        path.write_text(DAMAGED_RUNS[case])
    result = CliRunner().invoke(main, ["compare", *SHORT_ARGS, "--out", str(tmp_path / "c")])
    assert result.exit_code == 1 and isinstance(result.exception, SystemExit), result.output
    assert f"run file {path} is damaged" in result.output
    assert not (tmp_path / "c" / "compare.csv").exists()


@pytest.mark.slow
@pytest.mark.parametrize("field, value", [("mission_time_s", "fast"), ("distance_m", [1, 2]),
                                          ("messages", {"0": {"map": {"count": "many", "bytes": 1}}})])
def test_compare_with_a_wrongly_typed_run_file_writes_no_table(short_store, tmp_path, field, value):
    out = copy_store(short_store, tmp_path / "c")
    path = out / "runs" / "coordinated-1r-s0.json"
    record = json.loads(path.read_text())
    record["summary"][field] = value
    path.write_text(json.dumps(record))
    result = CliRunner().invoke(main, ["compare", *SHORT_ARGS, "--out", str(out)])
    assert result.exit_code == 1 and isinstance(result.exception, SystemExit), result.output
    assert "is damaged" in result.output
    assert not (out / "compare.csv").exists()


@pytest.mark.slow
def test_compare_refuses_other_settings_and_force_reruns(short_store, tmp_path):
    out = copy_store(short_store, tmp_path / "c")
    args = [a if a != "10" else "12" for a in SHORT_ARGS]
    result = CliRunner().invoke(main, ["compare", *args, "--out", str(out)])
    assert result.exit_code == 1 and "max_time_s 10.0 -> 12.0" in result.output
    result = CliRunner().invoke(main, ["compare", *args, "--force", "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert json.loads((out / "runs" / "coordinated-1r-s0.json").read_text())["config"]["max_time_s"] == 12.0


@pytest.mark.slow
def test_interrupted_run_is_not_stored_and_stops_the_sweep(short_store, tmp_path):
    """A real SIGINT 2.5 s into the first of two lab missions (each takes longer than that); the short
    sweep before it compiled the kernels, so the signal lands in the mission loop, not in its start."""
    import signal

    runs = plan(BASE.with_options(max_time_s=3000.0, stop_entropy_fraction=0.3), ["coordinated"], [1], 2)
    ran = []
    previous = signal.signal(signal.SIGALRM, lambda *_: signal.raise_signal(signal.SIGINT))
    signal.setitimer(signal.ITIMER_REAL, 2.5)
    try:
        with pytest.raises(KeyboardInterrupt):
            run_sweep(runs, tmp_path, workers=1, on_record=lambda key, rec: ran.append(key))
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    assert ran == [] and list((tmp_path / "runs").iterdir()) == []


@pytest.mark.slow
@pytest.mark.parametrize("workers, group", [(1, True), (2, True), (2, False)],
                         ids=["serial Ctrl-C", "pool Ctrl-C", "pool kill -INT parent"])
def test_ctrl_c_stops_compare_with_exit_130_and_stores_no_interrupted_run(tmp_path, workers, group):
    import os
    import signal
    import subprocess
    import sys
    from pathlib import Path

    exe = Path(sys.executable).with_name("entromap")
    out = tmp_path / "c"
    proc = subprocess.Popen([str(exe), "compare", "--robots", "1", "--strategies", "coordinated", "--seeds", "2",
                             "--sensor", "raycast", "--max-time", "3000", "--workers", str(workers), "--out", str(out)],
                            stderr=subprocess.PIPE, text=True, start_new_session=True,
                            env={**os.environ, "ENTROMAP_SAY_CTRL_C": "1"},
                            # as from a terminal: the full suite was seen to leave SIGINT ignored in this process,
                            # and an ignored signal stays ignored across exec
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    started = 0
    while started < workers:          # each worker (or the command itself) has begun its first mission
        line = proc.stderr.readline()
        assert line, f"the sweep ended before its missions started: {proc.communicate()}"
        started += line.strip() == ARMED_LINE
    (os.killpg if group else os.kill)(proc.pid, signal.SIGINT)
    err = proc.stderr.read()
    assert proc.wait(timeout=60) == 130, err
    assert "interrupted" in err and "Traceback" not in err
    stored = [json.loads(p.read_text()) for p in (out / "runs").glob("*.json")]
    assert all(r["summary"]["stop_reason"] != "interrupted" for r in stored)
    assert len(stored) < 2
