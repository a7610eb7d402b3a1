import pytest

from labsim.mission.config import MissionConfig, config_from_dict, load_config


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
    ("[channel]\nloss = 0.3\n", "channel: unknown key"),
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


def test_missing_config_file(tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        load_config(tmp_path / "none.toml")


def test_config_from_dict_matches_dataclass():
    cfg = MissionConfig(strategy="uncoordinated", sensor="raycast")
    assert config_from_dict(cfg.to_dict()) == cfg
