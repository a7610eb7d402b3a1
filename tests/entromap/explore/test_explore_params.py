import pytest

from entromap.config import from_dict, to_dict
from entromap.explore import ExploreParams


def test_defaults_are_valid_and_round_trip_through_the_config_loader():
    p = ExploreParams()
    assert p.occlusion_aware is False
    assert from_dict(ExploreParams, to_dict(p), "explore") == p
    assert from_dict(ExploreParams, {"kappa": 0.1}, "explore").kappa == 0.1


@pytest.mark.parametrize("field, value", [
    ("xi_bits", 0.0), ("xi_bits", float("nan")), ("kappa", -0.1),
    ("ground_clearance", -1.0), ("plane", "tilted"), ("gaze_directions", 4), ("gaze_directions", 7.5),
    ("occlusion_aware", "yes"), ("occlusion_threshold", 1.0), ("occlusion_threshold", 0.0),
])
def test_out_of_range_parameters_name_the_field(field, value):
    with pytest.raises(ValueError, match=field):
        ExploreParams(**{field: value})


def test_unknown_field_in_a_dict_is_an_error():
    with pytest.raises(ValueError, match="explore: unknown key.*speed"):
        from_dict(ExploreParams, {"speed": 1.0}, "explore")
