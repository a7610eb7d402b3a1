"""labsim.floorplan: generated floors of rooms along corridors load as worlds, every room reachable."""
import time

import numpy as np
import pytest
from scipy import ndimage

from labsim.clearance import ClearanceMap
from labsim.floorplan import floor_plan, write_floor_plan
from labsim.world import load_world

ROBOT_RADIUS_M, ROBOT_HEIGHT_M = 0.205, 0.475


def test_a_floor_loads_and_every_room_is_reachable_from_the_starts(tmp_path):
    spec = load_world(write_floor_plan(tmp_path / "f.toml", seed=3, width_m=14.0, depth_m=13.0, height_m=1.0, robots=3),
                      ROBOT_RADIUS_M, ROBOT_HEIGHT_M)
    assert len(spec.starts) == 3 and spec.name == "floor"
    rooms = [o for o in spec.objects if o.name.startswith("partition_")]
    assert rooms, "rooms are cut by partitions"
    res = 0.05
    clearance = ClearanceMap(spec.solids(), spec.bounds, (0.005, ROBOT_HEIGHT_M), res)
    labels, _ = ndimage.label(clearance.distance > ROBOT_RADIUS_M, np.ones((3, 3), bool))

    def label_at(x, y):
        return labels[int((x - clearance.origin[0]) / res), int((y - clearance.origin[1]) / res)]
    start = {label_at(x, y) for x, y, _ in spec.starts}
    assert len(start) == 1 and 0 not in start
    # wherever a robot fits with room to spare, it can get to from the corridors
    roomy = np.unique(labels[clearance.distance > ROBOT_RADIUS_M + 0.1])
    assert set(roomy.tolist()) == start


def test_the_same_seed_gives_the_same_floor():
    a = floor_plan(rng=np.random.default_rng(1))
    assert a == floor_plan(rng=np.random.default_rng(1))
    assert a != floor_plan(rng=np.random.default_rng(2))


@pytest.mark.parametrize("kwargs, message", [({"width_m": -1.0}, "width_m"), ({"rng": 0}, "rng must be"),
                                             ({"width_m": 5.0, "room_width_m": 0.5}, "too small")])
def test_bad_sizes_are_refused(kwargs, message):
    with pytest.raises(ValueError, match=message):
        floor_plan(**{"rng": np.random.default_rng(0), **kwargs})


@pytest.mark.slow
def test_a_50_by_30_m_floor_starts_in_seconds(tmp_path):
    """The ground truth, the scorer and the reachable free volume of a building floor (4.5 M voxels):
    linear in the volume (testing every voxel against every floor cell took over 11 minutes)."""
    from labsim.mission.metrics import MapScorer
    from labsim.mission.reachable import reachable_free
    from entromap.body import RobotBody
    spec = load_world(write_floor_plan(tmp_path / "big.toml", seed=0, robots=2))
    t0 = time.perf_counter()
    scorer = MapScorer(spec, 0.1)
    clearance = ClearanceMap(spec.solids(), spec.bounds, (0.005, ROBOT_HEIGHT_M), 0.02)
    seen = reachable_free(scorer.truth, clearance, RobotBody(), [s[:2] for s in spec.starts], 4.0, spec.solids())
    assert time.perf_counter() - t0 < 120.0
    assert scorer.truth.grid.n_voxels == 500 * 300 * 30
    # the camera sees up to about 1.2 m, on rays that return: a third of the 3 m floor's free volume, none above
    share = seen.sum() / scorer.truth.free.sum()
    assert 0.3 < share < 0.5
    assert not seen[:, :, 14:].any()
