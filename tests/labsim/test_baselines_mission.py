"""Each baseline strategy explores a small world to completion (issue 6): one robot, ray-cast sensor."""
import pytest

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
    # nearest-frontier and utility-reduction search the sensor's plane only, so they stop with
    # the floor and ceiling layers near the walls unseen (about 85% observed); coverage sees ~99%.
    assert mission["accuracy"]["observed_free_share"] > 0.8
    # (scored without the free face layer at the floor and walls, which held most agreements before)
    assert mission["accuracy"]["occupied_precision"] > 0.7


def test_entropy_falls_well_below_the_start(mission):
    # One observation lowers a voxel's entropy only from 7 to 6.8 bits, and the volume
    # holds voxels no view reaches, so a map observed everywhere once sits near 0.97.
    assert mission["final_entropy_fraction"] < 0.975
    assert mission["initial_entropy_bits"] - mission["final_entropy_bits"] > 700
