"""Whole missions through doors: robots plan around walls and keep going until no frontier is reachable."""
import pytest

from labsim.mission.config import MissionConfig
from labsim.mission.runner import MissionRunner

pytestmark = pytest.mark.slow     # whole missions

# Two rooms: the east one is seen only through a 0.9 m door at the north end of the dividing
# wall, so every view of it from the start is blocked: the robot must drive round the wall.
BEHIND_A_DOOR = """\
name = "door"
bounds = [[0.0, 0.0, 0.0], [4.0, 2.5, 0.7]]
[room]
wall_height = 1.0
[[objects]]
type = "box"
name = "divider"
size = [0.1, 1.6, 1.0]
position = [2.0, 0.8, 0.5]
[[objects]]
type = "box"
name = "crate"
size = [0.4, 0.4, 0.35]
position = [3.3, 0.6, 0.175]
[[starts]]
x = 0.5
y = 0.5
yaw = 0.0
[[starts]]
x = 1.2
y = 0.5
yaw = 1.57
"""


@pytest.fixture(scope="module", params=[("coordinated", 1), ("coordinated", 2), ("nearest-frontier", 1)])
def door_mission(request, tmp_path_factory):
    world = tmp_path_factory.mktemp("door") / "door.toml"
    world.write_text(BEHIND_A_DOOR)
    strategy, robots = request.param
    cfg = MissionConfig(world=str(world), robots=robots, strategy=strategy, sensor="raycast", seed=0,
                        max_time_s=1500.0, stop_entropy_fraction=0.05)
    return MissionRunner(cfg).run()


def test_the_robots_go_through_the_door_and_see_the_room_behind_it(door_mission):
    east = [x for log in door_mission.logs for _, x, _ in log.path if x > 2.3]
    assert east, "no robot entered the east room"
    s = door_mission.summary
    assert s["reachable_free_share"] >= 0.99
    assert s["time_to_0.99_reachable_free_observed_s"] is not None


def test_no_robot_is_done_while_a_frontier_is_reachable(door_mission):
    s = door_mission.summary
    # a robot that stopped for good did so only once the team had seen what can be seen
    if s["stop_reason"] == "all_done":
        assert s["reachable_free_share"] >= 0.99
    for i, done_at in s["done_at_s"].items():
        assert done_at >= s["time_to_0.99_reachable_free_observed_s"]


def test_robots_are_seldom_idle(door_mission):
    s = door_mission.summary
    for idle in s["idle_s"].values():        # done, or stopped where it stood, while the mission ran
        assert idle <= 0.05 * s["mission_time_s"]
