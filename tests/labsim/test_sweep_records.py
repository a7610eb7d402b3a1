"""A sweep's stored run records are checked before they are trusted: each must be the run its file
name and its configuration say, with figures that are finite and in range."""
import json

import pytest
from click.testing import CliRunner
from hostile import disk_limit

from cli.main import main
from labsim.experiments.sweep import stored_records, config_hash, plan, run_sweep
from labsim.mission.config import MissionConfig

SHORT = MissionConfig(sensor="raycast", world="box", max_time_s=10.0)


def _record(strategy="coordinated", robots=1, seed=0):
    """A well-formed record of a finished run, as run_one writes it."""
    config = SHORT.with_options(strategy=strategy, robots=robots, seed=seed).to_dict()
    summary = {"mission_time_s": 10.0, "final_entropy_fraction": 0.8, "wall_time_s": 3.2, "overlap_rate": 0.0,
               "workload_cv": 0.0, "stop_reason": "time_limit", "time_to_0.9_free_observed_s": None,
               "accuracy": {"observed_free_share": 0.7, "occupied_precision": 0.9, "occupied_recall": 0.5},
               "time_to_entropy_fraction_s": {"0.9": 4.0, "0.5": None}, "distance_m": {"0": 1.5},
               "messages": {"0": {"viewpoint": {"count": 2, "bytes": 208}}}}
    return {"strategy": strategy, "robots": robots, "seed": seed, "config_hash": config_hash(config),
            "config": config, "status": "ok", "summary": summary, "entropy": [[0.0, 100.0], [10.0, 80.0]]}


def _rehash(record):
    record["config_hash"] = config_hash(record["config"])


TAMPERED = {
    "seed edited": (lambda r: r.update(seed=1), "it records run coordinated-1r-s1"),
    "config edited": (lambda r: r["config"].update(voxel_size_m=0.2), "does not match its config_hash"),
    "config of another run": (lambda r: (r["config"].update(strategy="gradient"), _rehash(r)),
                              "its configuration is that of"),
    "negative distance": (lambda r: r["summary"]["distance_m"].update({"0": -3.0}), "distance_m.0 is -3.0"),
    "fraction above one": (lambda r: r["summary"].update(final_entropy_fraction=7.5), "final_entropy_fraction"),
    "time beyond the limit": (lambda r: r["summary"].update(mission_time_s=1e9), "mission_time_s"),
    "negative count": (lambda r: r["summary"]["messages"]["0"]["viewpoint"].update(count=-2), "message count"),
    "negative entropy": (lambda r: r["entropy"].append([11.0, -5.0]), "entropy is -5.0"),
}


def test_an_untouched_record_is_trusted(tmp_path):
    (tmp_path / "coordinated-1r-s0.json").write_text(json.dumps(_record()))
    assert list(stored_records(tmp_path)) == ["coordinated-1r-s0.json"]


@pytest.mark.parametrize("case", sorted(TAMPERED))
def test_a_tampered_record_is_refused_naming_its_file(tmp_path, case):
    edit, problem = TAMPERED[case]
    record = _record()
    edit(record)
    path = tmp_path / "coordinated-1r-s0.json"
    path.write_text(json.dumps(record))
    with pytest.raises(ValueError, match=f"run file {path} is damaged") as caught:
        stored_records(tmp_path)
    assert problem in str(caught.value)


@pytest.mark.slow      # compare plans with its world (3 s)
def test_compare_refuses_a_folder_with_a_record_under_another_runs_name(tmp_path):
    """A record renamed to seed 1 would be reused as seed 1: seed 0 twice in the table, seed 1 missing."""
    store = tmp_path / "c" / "runs"
    store.mkdir(parents=True)
    (store / "coordinated-1r-s0.json").write_text(json.dumps(_record(seed=0)))
    (store / "coordinated-1r-s1.json").write_text(json.dumps(_record(seed=0)))
    result = CliRunner().invoke(main, ["compare", "--world", "box", "--robots", "1", "--strategies", "coordinated",
                                       "--seeds", "2", "--max-time", "10", "--out", str(tmp_path / "c")])
    assert result.exit_code == 1 and "coordinated-1r-s1.json is damaged (it records run coordinated-1r-s0)" \
        in result.output, result.output
    assert not (tmp_path / "c" / "compare.csv").exists()


def test_a_record_that_cannot_be_stored_stops_the_sweep_naming_its_file(tmp_path):
    """A full disk while a run's record is written: OSError naming the record, no half-written file."""
    (key, cfg), = plan(SHORT, ["coordinated"], [1], 1)
    failing = [(key, {**cfg, "world": str(tmp_path / "missing.toml")})]     # a run that fails at once
    with disk_limit(100), pytest.raises(OSError) as caught:
        run_sweep(failing, tmp_path / "c", workers=1)
    assert caught.value.filename == str(tmp_path / "c" / "runs" / f"{key.name}.json")
    assert list((tmp_path / "c" / "runs").iterdir()) == []
