import pytest

from labsim.mission.config import DeployConfig, MissionConfig, config_from_dict, load_config


def test_defaults_round_trip_through_toml(tmp_path):
    import tomli_w

    cfg = MissionConfig(robots=3, seed=7)
    path = tmp_path / "m.toml"
    path.write_text(tomli_w.dumps(cfg.to_dict()))
    assert load_config(path) == cfg


def test_nested_sections_and_faults_load(tmp_path):
    path = tmp_path / "m.toml"
    path.write_text('robots = 2\n[channel]\nloss_rate = 0.3\n[[faults]]\nrobot = 1\nfail_at_s = 100.0\n')
    cfg = load_config(path)
    assert cfg.channel.loss_rate == 0.3
    assert cfg.faults[0].robot == 1 and cfg.faults[0].fail_at_s == 100.0


@pytest.mark.parametrize("text, message", [
    ("robts = 2\n", "unknown key"),
    ("robots = 'two'\n", "expected an integer"),
    ("[channel]\nloss = 0.3\n", "unknown key channel.loss"),
    ("[channel]\nloss_rate = 1.5\n", "loss_rate"),
    ("strategy = 'random'\n", "unknown strategy"),
    ("sensor = 'lidar'\n", "sensor must be one of"),
    ("robots = 2\n[[faults]]\nrobot = 5\n", "fault names robot 5"),
    ("robots = = 2\n", "not valid TOML"),
])
def test_bad_config_names_file_and_problem(tmp_path, text, message):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ValueError, match=message) as info:
        load_config(path)
    assert "bad.toml" in str(info.value) or "fault" in str(info.value) or "strategy" in str(info.value) \
        or "sensor" in str(info.value)


def test_every_bad_key_of_a_file_in_one_message_with_the_closest_names(tmp_path):
    path = tmp_path / "typos.toml"
    path.write_text("robtos = 3\nzzzz = 1\n[explore]\nkapa = 2.0\n[agent]\nmax_rang_m = 3.0\n"
                    "[[faults]]\nrobot = 0\nfail_at = 10.0\n")
    with pytest.raises(ValueError) as info:
        load_config(path)
    message = str(info.value)
    assert message.startswith(f"{path}: unknown keys ")
    for part in ("robtos (did you mean 'robots'", "explore.kapa (did you mean 'kappa'?)",
                 "agent.max_rang_m (did you mean 'max_range_m'?)", "faults[0].fail_at (did you mean 'fail_at_s'?)",
                 "zzzz (the top table has acquire_clearance_m, "):
        assert part in message, message


def test_a_mistyped_strategy_or_sensor_names_the_closest():
    with pytest.raises(ValueError, match=r"unknown strategy 'coordinatd' \(did you mean 'coordinated'"):
        MissionConfig(strategy="coordinatd")
    with pytest.raises(ValueError, match=r"got 'raycats' \(did you mean 'raycast'\?\)"):
        MissionConfig(sensor="raycats")


def test_missing_config_file(tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        load_config(tmp_path / "none.toml")


def test_config_from_dict_matches_dataclass():
    cfg = MissionConfig(strategy="uncoordinated", sensor="raycast")
    assert config_from_dict(cfg.to_dict()) == cfg


# -- settings the landed code accepted silently or crashed on later ------------------------------------------

SILENT = {
    "bins 0": ("bins = 0\n", r"bins must be an integer in \[2, 1024\]"),
    "bins 1": ("bins = 1\n", r"bins must be an integer in \[2, 1024\]"),
    "bins 100000": ("bins = 100000\n", r"bins must be an integer in \[2, 1024\]"),
    "voxel inf": ("voxel_size_m = inf\n", "voxel_size_m must be a finite number > 0"),
    "voxel nan": ("voxel_size_m = nan\n", "voxel_size_m must be a finite number > 0"),
    "max_time inf": ("max_time_s = inf\n", "max_time_s must be a finite number > 0"),
    "max range 0": ("[agent]\nmax_range_m = 0.0\n", "AgentParams.max_range_m must be a finite number > 0"),
    "max range -1": ("[agent]\nmax_range_m = -1.0\n", "AgentParams.max_range_m must be a finite number > 0"),
    "shared points 0": ("[agent]\nmax_shared_points = 0\n", "AgentParams.max_shared_points must be an integer >= 1"),
    "localization nan": ("[localization]\nnoise_xy_m = nan\n", "localization.noise_xy_m must be a finite number >= 0"),
    "localization inf": ("[localization]\nnoise_yaw_rad = inf\n", "localization.noise_yaw_rad must be a finite"),
    "fault noise -1": ("[[faults]]\nrobot = 0\nnoise_xy_m = -1.0\n", r"faults \(robot 0\).noise_xy_m must be"),
    "fail_at nan": ("[[faults]]\nrobot = 1\nfail_at_s = nan\n", r"faults \(robot 1\).fail_at_s must be a finite"),
    "fail_at -5": ("[[faults]]\nrobot = 1\nfail_at_s = -5.0\n", r"faults \(robot 1\).fail_at_s must be"),
    "two faults": ("[[faults]]\nrobot = 1\nfail_at_s = 10.0\n[[faults]]\nrobot = 1\nnoise_xy_m = 0.5\n",
                   "two faults name robot 1"),
    "free volume 2": ("free_volume_fraction = 2.0\n", r"free_volume_fraction must be a finite number in \(0, 1\]"),
    "snapshots 1000": ("snapshots = 1000\n", r"snapshots must be an integer in \[1, 12\]"),
    "jitter nan": ("start_jitter_m = nan\n", "start_jitter_m must be a finite number >= 0"),
    "latency nan": ("[channel]\nlatency_s = nan\n", "ChannelParams.latency_s must be a finite number >= 0"),
    "bandwidth inf": ("[channel]\nbandwidth_bps = inf\n", "ChannelParams.bandwidth_bps must be a finite number > 0"),
    "gaze 4": ("[explore]\ngaze_directions = 4\n", r"ExploreParams.gaze_directions must be an integer in \[8, 1440\]"),
    "deploy door": ("[deploy]\nmode = 'door'\n", "deploy.mode must be one of starts, entrance, got 'door'"),
    "deploy key": ("[deploy]\nspacing_m = 0.5\n", r"unknown key deploy.spacing_m \(deploy has gap_m, interval_s, mode\)"),
    "deploy gap -1": ("[deploy]\ngap_m = -1.0\n", "deploy.gap_m must be a finite number >= 0"),
    "deploy interval nan": ("[deploy]\ninterval_s = nan\n", "deploy.interval_s must be a finite number >= 0"),
}


@pytest.mark.parametrize("case", sorted(SILENT))
def test_bad_settings_are_refused_naming_file_and_field(tmp_path, case):
    text, message = SILENT[case]
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ValueError, match=message) as info:
        load_config(path)
    assert str(path) in str(info.value)


# -- checks against the world and the machine, before the mission (items 2, 8, 9) ------------------------------

def test_team_larger_than_the_worlds_start_poses_is_refused():
    from labsim.mission.preflight import check_mission

    with pytest.raises(ValueError, match=r"robots = 5, but world 'box' .* has start poses for 4 robot\(s\) "
                                         r"\(\[\[starts\]\]\); add start poses, or deploy the team from its entrance"):
        check_mission(MissionConfig(world="box", robots=5))
    assert check_mission(MissionConfig(world="box", robots=4)).name == "box"


def test_deploy_defaults_to_the_start_poses_all_at_once_and_round_trips(tmp_path):
    import tomli_w

    cfg = MissionConfig()
    assert cfg.deploy == DeployConfig(mode="starts") and cfg.deploy.start_time_s(5) == 0.0
    entrance = cfg.with_deploy("entrance")
    assert entrance.deploy.mode == "entrance" and cfg.with_deploy(None) is cfg
    assert [entrance.deploy.start_time_s(k) for k in range(3)] == [0.0, 6.0, 12.0]
    path = tmp_path / "m.toml"
    path.write_text(tomli_w.dumps(entrance.to_dict()))
    assert 'mode = "entrance"' in path.read_text() and load_config(path) == entrance


def test_a_team_deployed_from_the_entrance_needs_no_start_poses_up_to_the_marker_limit():
    from labsim.mission.preflight import check_mission
    from labsim.robot import MAX_ROBOTS

    hall = MissionConfig(world="hall", robots=16).with_deploy("entrance")
    assert check_mission(hall).name == "hall"                    # four start poses, sixteen robots
    with pytest.raises(ValueError, match=rf"robots = {MAX_ROBOTS + 1}, but the robots' markers .* are unique for at "
                                         rf"most {MAX_ROBOTS} robots"):
        check_mission(MissionConfig(world="hall", robots=MAX_ROBOTS + 1).with_deploy("entrance"))
    with pytest.raises(ValueError, match=r"robots = 15 do not fit at world 'box''s entrance: .*box.toml: the entrance "
                                         r"at \(0.45, 0.4\) holds 6 robot\(s\) 0.56 m apart, not 15"):
        check_mission(MissionConfig(world="box", robots=15).with_deploy("entrance"))


def test_voxels_larger_than_the_world_are_refused():
    from labsim.mission.preflight import check_mission

    with pytest.raises(ValueError, match="voxel_size_m = 10 does not suit world 'box'.*no voxel centre"):
        check_mission(MissionConfig(world="box", voxel_size_m=10.0))


def test_grid_too_large_for_memory_is_refused_with_the_figures():
    from labsim.mission.preflight import BYTES_PER_ROBOT_VOXEL, BYTES_PER_VOXEL, available_memory, check_mission

    have = available_memory()
    assert have and have > 0
    # box: 2.5 x 2.5 x 0.7 m, 2 robots; voxels whose per-voxel terms alone ask for twice what is available
    voxel = (2.5 * 2.5 * 0.7 * (BYTES_PER_VOXEL + 2 * BYTES_PER_ROBOT_VOXEL) / (2 * have)) ** (1 / 3)
    with pytest.raises(ValueError, match=r"a mission needs an estimated [\d.]+ GB, [\d.]+ GB is available"):
        check_mission(MissionConfig(world="box", voxel_size_m=voxel))
    check_mission(MissionConfig(world="box", voxel_size_m=0.05))


def test_the_budget_admits_eight_robots_on_a_building_floor_in_4_gb():
    """The issue's target mission (50 x 30 x 3 m at 0.1 m, 8 robots, peak <= 4 GB) is budgeted under 4 GB,
    its bounds' voxels at <= 100 bytes each and <= 60 bytes per robot for each it may observe."""
    from labsim.mission.preflight import (BYTES_PER_CLEARANCE_CELL, BYTES_PER_ROBOT, BYTES_PER_ROBOT_VOXEL,
                                          BYTES_PER_VOXEL, clearance_cells, mission_bytes)

    voxels, cells = 500 * 300 * 30, clearance_cells([[0, 0, 0], [50, 30, 3]])
    assert cells == 5004 * 3004
    assert mission_bytes(voxels, cells, 8) <= 4e9
    assert BYTES_PER_VOXEL + BYTES_PER_CLEARANCE_CELL * cells / voxels <= 100 and BYTES_PER_ROBOT_VOXEL <= 60
    assert mission_bytes(voxels, cells, 8) - mission_bytes(voxels, cells, 7) == voxels * BYTES_PER_ROBOT_VOXEL \
        + BYTES_PER_ROBOT
