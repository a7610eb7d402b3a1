"""The rerun recorder, read back with rerun's own dataframe API (a local catalog server over the .rrd)."""
from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

from cli.main import main
from entromap import Pose, VoxelMap
from labsim.mission.record import MissionView, RerunRecorder, RobotView, find_recording

TIMES = [5.0 * (k + 1) for k in range(12)]


@pytest.fixture(scope="module", autouse=True)
def _viz_extra():
    """The viz extra, imported as the tests run: at collection every worker would pay for it."""
    pytest.importorskip("rerun", reason="the viz extra (rerun-sdk) is not installed")
    pytest.importorskip("datafusion", reason="rerun's dataframe API needs rerun-sdk[catalog]")


def _read(path):
    """The recording as a pyarrow table on the sim_time index, through rerun's catalog server."""
    import rerun as rr
    with rr.server.Server(datasets={"mission": [str(path)]}) as server:
        client = server.client()          # the query runs through the client: keep it alive until it has
        return client.get_dataset("mission").reader(index="sim_time").to_arrow_table()


def _seconds(column):
    return [None if v is None else v.total_seconds() for v in column.to_pylist()]


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    """Twelve cycles of two robots over a real map that grows, then the end."""
    d = tmp_path_factory.mktemp("rec")
    m = VoxelMap(0.1, 128, ((0, 0, 0), (4, 4, 2)))
    rng = np.random.default_rng(0)
    rec = RerunRecorder(d / "mission.rrd", map_interval_s=20.0, color_by="coverage")
    paths = [[(0.0, 1.0, 1.0)], [(0.0, 3.0, 3.0)]]
    occupied = []
    for k, t in enumerate(TIMES):
        wall = np.column_stack([np.full(1500, 3.55), rng.uniform(0, 4, 1500), rng.uniform(0, 2, 1500)])
        m.integrate(wall, [0.5 + 0.2 * k, 2.0, 1.0])
        robots = []
        for i in range(2):
            x, y = 1.0 + 0.1 * k, 1.0 + 2 * i
            paths[i].append((t, x, y))
            vp = (t, np.array([x + 0.5, y, 0.4]), np.array([1.0, 0.0, 0.0])) if k else None
            robots.append(RobotView((x, y, 0.1 * k), Pose([x, y, 0.4], yaw=0.1 * k, pitch=0.2), list(paths[i]),
                                    vp, 1.5, 0.5))
        rec.on_cycle(MissionView(t, m, (t, m.entropy(), m.entropy() + 10, m.entropy() + 20), robots))
        occupied.append(len(m.occupied_centres()))
    rec.finish(62.0, m, {"mission_time_s": 62.0})
    return d, rec, occupied, m


def test_recording_holds_every_entity_at_the_simulated_times(recording):
    d, rec, occupied, m = recording
    table = _read(d / "mission.rrd")
    cols = set(table.column_names)
    for entity in ["/world/map/occupied:Boxes3D:centers", "/entropy/team:Scalars:scalars",
                   "/entropy/robot0:Scalars:scalars", "/entropy/robot1:Scalars:scalars", "/summary:TextDocument:text"]:
        assert entity in cols, entity
    for i in range(2):
        for part in ["base:Arrows3D:vectors", "path:LineStrips3D:strips", "camera:Transform3D:translation",
                     "camera:Pinhole:image_from_camera", "viewpoint:Points3D:positions", "gaze:Arrows3D:vectors"]:
            assert f"/world/robots/{i}/{part}" in cols, (i, part)
    times = _seconds(table.column("sim_time"))
    assert times == TIMES + [62.0]
    team = table.column("/entropy/team:Scalars:scalars").to_pylist()
    bits = [v[0] for v in team if v is not None]
    assert len(bits) == len(TIMES) and all(a > b for a, b in zip(bits, bits[1:]))   # the entropy falls


def test_map_is_logged_at_most_once_per_interval_and_at_the_end(recording):
    d, rec, occupied, m = recording
    table = _read(d / "mission.rrd")
    times = _seconds(table.column("sim_time"))
    centers = table.column("/world/map/occupied:Boxes3D:centers").to_pylist()
    logged = [(t, len(c)) for t, c in zip(times, centers) if c is not None]
    assert [t for t, _ in logged] == [5.0, 25.0, 45.0, 62.0] and rec.map_logs == 4
    assert logged[1][1] == occupied[TIMES.index(25.0)]
    assert logged[-1][1] == len(m.occupied_centres())
    got = np.array(centers[-1])
    np.testing.assert_allclose(np.sort(got, axis=0), np.sort(m.occupied_centres(), axis=0), atol=1e-6)


def test_viewpoint_and_gaze_follow_the_views(recording):
    d, *_ = recording
    table = _read(d / "mission.rrd")
    gaze = table.column("/world/robots/1/gaze:Arrows3D:vectors").to_pylist()
    first = next(k for k, g in enumerate(gaze) if g is not None)
    assert first == 1                                          # no viewpoint in the first cycle
    np.testing.assert_allclose(gaze[first][0], [1.5, 0.0, 0.0])   # gaze scaled to r
    origins = table.column("/world/robots/1/camera:Transform3D:translation").to_pylist()
    np.testing.assert_allclose(origins[3][0], [1.3, 3.0, 0.4], atol=1e-6)


def test_no_temporary_file_is_left_and_a_failed_recording_leaves_nothing(recording, tmp_path):
    d, *_ = recording
    assert sorted(p.name for p in d.iterdir()) == ["mission.rrd"]
    assert find_recording(d) == d / "mission.rrd"
    rec = RerunRecorder(tmp_path / "x.rrd")
    rec.abort()
    assert list(tmp_path.iterdir()) == []


def test_bad_arguments_and_files(tmp_path):
    with pytest.raises(ValueError, match="end in .rrd"):
        RerunRecorder(tmp_path / "x.txt")
    with pytest.raises(ValueError, match="does not exist"):
        RerunRecorder(tmp_path / "missing" / "x.rrd")
    (tmp_path / "fake.rrd").write_bytes(b"not a recording")
    with pytest.raises(ValueError, match="not a rerun recording"):
        find_recording(tmp_path / "fake.rrd")
    (tmp_path / "empty").mkdir()
    with pytest.raises(ValueError, match="no .rrd recording"):
        find_recording(tmp_path / "empty")


def test_view_without_a_display_says_how_to_open_it(recording, monkeypatch):
    d, *_ = recording
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    res = CliRunner().invoke(main, ["view", str(d)])
    assert res.exit_code == 1 and "no display" in res.output and "--web" in res.output
    assert len(res.output.strip().splitlines()) == 1


@pytest.mark.slow
def test_default_mission_recording_reads_back_and_stays_under_50_mb(tmp_path):
    out = tmp_path / "run"
    res = CliRunner().invoke(main, ["mission", "--out", str(out), "--record", "mission.rrd", "--quiet"])
    assert res.exit_code == 0, res.output
    rrd = out / "mission.rrd"
    assert rrd.stat().st_size < 50e6
    table = _read(rrd)
    times = _seconds(table.column("sim_time"))
    summary = json.loads((out / "summary.json").read_text())
    assert max(times) == pytest.approx(summary["mission_time_s"])
    cols = set(table.column_names)
    assert "/world/map/occupied:Boxes3D:centers" in cols and "/entropy/team:Scalars:scalars" in cols
    for i in range(summary["robots"]):
        assert f"/world/robots/{i}/camera:Pinhole:image_from_camera" in cols
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]
