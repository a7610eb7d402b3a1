"""Each baseline strategy explores a small world to completion: one robot, ray-cast sensor."""
import math

import numpy as np
import pytest

from entromap import VoxelMap
from labsim.mission.config import MissionConfig
from labsim.mission.runner import MissionRunner

pytestmark = pytest.mark.slow     # whole missions


@pytest.fixture(scope="module", params=["nearest-frontier", "utility-reduction", "coverage"])
def mission(request):
    cfg = MissionConfig(world="box", robots=1, strategy=request.param, sensor="raycast", seed=0, max_time_s=900.0)
    return MissionRunner(cfg).run().summary


def test_the_mission_ends_because_the_robot_is_done(mission):
    # Neither the time limit nor an interruption: the strategy ran out of targets
    # (all_done) or the map reached the entropy target.
    assert mission["stop_reason"] in ("all_done", "entropy_fraction")
    assert mission["mission_time_s"] < 900.0
    assert mission["viewpoints"]["0"] >= 3 and mission["distance_m"]["0"] > 0.5


def test_most_of_the_free_volume_is_observed(mission):
    # every strategy falls back on views of the 3-D frontier anywhere in the map, so a robot stops
    # exploring only once what it can reach is seen (94-99.9 % on seeds 0-2 when this was written)
    assert mission["accuracy"]["observed_free_share"] > 0.9


def test_ray_cast_occupied_voxels_lie_at_obstacles(mission):
    # ray-cast end points lie on surfaces to within millimetres: an occupied voxel more than a voxel
    # away from every obstacle is a mapping error, not noise (none on seeds 0-2)
    assert mission["accuracy"]["occupied_precision"] > 0.95


def once_observed_fraction(summary) -> float:
    """The entropy fraction of a map whose every voxel was observed exactly once, by the missions' model."""
    m = VoxelMap(summary["voxel_size_m"], summary["bins"], ((0, 0, 0), (1, 1, 1)), MissionConfig().sensor_model)
    m.integrate(np.array([[0.95, 0.55, 0.55]]), np.array([0.05, 0.55, 0.55]))
    return float(m.voxel_entropy(np.array([[0.55, 0.55, 0.55]]))[0] / math.log2(summary["bins"]))


def test_entropy_falls_below_a_map_observed_everywhere_once(mission):
    # the volume holds voxels no view reaches (at fraction 1), so this takes repeated views of most of it
    assert mission["final_entropy_fraction"] < once_observed_fraction(mission) < 1.0
