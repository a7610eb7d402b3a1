"""Missions deployed from a world's entrance: the team starts in one cluster and leaves it robot by robot."""
import math

import numpy as np
import pytest

from labsim.mission.config import DeployConfig, MissionConfig
from labsim.mission.runner import MissionRunner


@pytest.mark.slow   # a short ray-cast mission (about 10 s)
def test_an_entrance_mission_starts_the_team_together_and_sends_it_off_one_by_one():
    cfg = MissionConfig(world="lab", robots=3, sensor="raycast", max_time_s=40.0, deploy=DeployConfig(mode="entrance"))
    result = MissionRunner(cfg).run()
    starts = np.array([log.path[0][1:3] for log in result.logs])
    first = [log.viewpoints[0][0] for log in result.logs]
    entrance = (0.9, 0.45)
    assert all(math.hypot(x - entrance[0], y - entrance[1]) < 1.2 for x, y in starts)
    gaps = np.hypot(*(starts[:, None] - starts[None]).transpose(2, 0, 1))[np.triu_indices(3, 1)]
    assert gaps.min() >= 0.56 - 1e-9
    # robot k acquires its first batch from k * interval_s on and chooses its first view after it
    assert [round(t - k * cfg.deploy.interval_s, 6) for k, t in enumerate(first)] == [cfg.acquisition_time_s] * 3
    assert result.logs[2].path[1][0] >= 2 * cfg.deploy.interval_s    # the robot at the door stood until its turn


@pytest.mark.slow   # 8 robots on the 160 m2 floor: the ground truth and a minute of mission (a minute or two)
def test_eight_robots_enter_the_floor_and_explore_it():
    cfg = MissionConfig(world="floor", robots=8, sensor="raycast", max_time_s=50.0,
                        deploy=DeployConfig(mode="entrance"))
    summary = MissionRunner(cfg).run().summary
    assert summary["stop_reason"] == "time_limit" and summary["world"] == "floor"
    assert all(n >= 1 for n in summary["acquisitions"].values())    # the last leaves at 42 s and acquires
    assert summary["final_entropy_fraction"] < 1.0


@pytest.mark.slow   # the floor's ground truth and half a minute of five robots (about 20 s)
def test_no_robot_maps_an_obstacle_where_its_teammates_wait_their_turn():
    # Robots 5-7 stand at the entrance until 30, 36 and 42 s. Announced as the mission starts, their
    # bodies cut the rays of the robots that leave before them: no phantom obstacles for the planners.
    cfg = MissionConfig(world="floor", robots=8, sensor="raycast", max_time_s=29.0, deploy=DeployConfig(mode="entrance"))
    result = MissionRunner(cfg).run()
    ring = np.linspace(0, 2 * np.pi, 16, endpoint=False)
    for log in result.logs[5:]:
        x, y = log.path[0][1:3]
        body = np.column_stack([x + 0.15 * np.cos(ring), y + 0.15 * np.sin(ring), np.full(16, 0.2)])
        for k, m in enumerate(result.robot_maps[:5]):
            assert m.expected_coverage(body).max() <= 0.5, (k, x, y)


@pytest.mark.slow   # eight robots through the offices' corridor until 150 s (about 10 s)
def test_teammates_scanned_on_their_way_leave_no_obstacle_on_it():
    # Range noise puts some returns off a teammate's near side in front of it, outside its body: kept,
    # they stayed as obstacles on the 0.9 m corridor the team leaves the entrance by (one held robot 7
    # at the door for 54 s in this mission). Cut within 2 σ(z) of the body, none stays on any path.
    from scipy import ndimage

    from entromap.body import RobotBody
    from entromap.geometry import distance_to_segment
    from entromap.navigation import Traversability
    cfg = MissionConfig(world="offices", robots=8, seed=8, sensor="raycast", max_time_s=150.0,
                        deploy=DeployConfig(mode="entrance"))
    runner = MissionRunner(cfg)
    result = runner.run()
    truth, body = runner.spec.ground_truth(cfg.voxel_size_m), RobotBody()
    band = truth.coverage[:, :, 1:5].max(axis=2) > 0            # z 0.1-0.5 m: the body's band
    solid = ndimage.binary_dilation(np.pad(band, 1, constant_values=True), np.ones((5, 5), bool))[1:-1, 1:-1]
    cells = np.argwhere(~solid)
    centres = (cells + 0.5) * cfg.voxel_size_m
    on_paths = np.zeros(band.shape, dtype=bool)
    for log in result.logs:
        path = np.array([p[1:] for p in log.path])
        for a, b in zip(path[:-1], path[1:]):
            on_paths[tuple(cells[distance_to_segment(centres, a, b) <= body.radius_m + 0.1].T)] = True
    assert on_paths.sum() > 500                                  # the team drove the corridor and the rooms
    for k, m in enumerate(result.robot_maps):
        ghosts = Traversability(m, body, 0.1, 0.1).obstacle & on_paths
        assert not ghosts.any(), (k, ((np.argwhere(ghosts) + 0.5) * cfg.voxel_size_m).tolist())
