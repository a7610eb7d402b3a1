"""Navigation over the robot's own map: traversability, geodesic paths, and bad input."""
import numpy as np
import pytest

from entromap import VoxelMap
from entromap.body import RobotBody
from entromap.navigation import Obstacle, PathField, Traversability, line_of_sight

BODY = RobotBody()
MARGIN, CLEARANCE = 0.1, 0.1


def wall_map(gap=None):
    """4 x 4 x 0.7 m, observed free everywhere except a wall at x = 2 (y < 3, or with a door ``gap``)."""
    m = VoxelMap(0.1, 128, ((0, 0, 0), (4.0, 4.0, 0.7)))
    zs = np.arange(0.05, 0.7, 0.1)
    ys = np.arange(0.05, 3.0, 0.1)
    if gap is not None:
        ys = ys[(ys < gap[0]) | (ys > gap[1])]
    for _ in range(3):
        for z in zs:
            for x0 in (0.05, 3.95):                       # rays from both sides end on the wall
                m.integrate(np.column_stack([np.full(len(ys), 2.05), ys, np.full(len(ys), z)]), [x0, 1.5, z])
            beyond = np.arange(3.05, 4.0, 0.1)            # and free space past the wall's end
            m.integrate(np.column_stack([np.full(len(beyond), 3.95), beyond, np.full(len(beyond), z)]), [0.05, 3.5, z])
    return m


def grid(m, position=(0.5, 0.5), **kw):
    return Traversability(m, BODY, MARGIN, CLEARANCE, position=position, **kw)


def test_the_body_fits_only_clear_of_obstacles_by_its_radius_and_margin():
    g = grid(wall_map())
    centres = g.centres()
    fits = np.isfinite(g.cost) & (g.cost == 1.0)
    near_wall = (np.abs(centres[..., 0] - 2.05) < BODY.radius_m + MARGIN) & (centres[..., 1] < 3.0)
    assert g.obstacle[20, :30].all() and not fits[near_wall].any()
    # the bounds are walls too
    assert not fits[0, :].any() and not fits[:, -1].any()
    assert fits[10, 10] and fits[30, 10]


def test_the_path_goes_round_the_wall_and_is_shortened_to_a_few_waypoints():
    m = wall_map()
    field = PathField(grid(m), (0.5, 0.5))
    path = field.path_to((3.5, 0.5))
    assert path is not None and len(path.waypoints) <= 8
    assert np.allclose(path.waypoints[0], (0.5, 0.5)) and np.allclose(path.waypoints[-1], (3.5, 0.5))
    assert path.waypoints[:, 1].max() > 3.0                         # round the end of the wall
    assert path.length_m > 2 * (3.0 - 0.5) + 1.0                    # far longer than the 3 m straight line
    g = field.grid
    assert all(line_of_sight(g, a, b) for a, b in zip(path.waypoints[:-1], path.waypoints[1:]))
    assert field.distance_to([(3.5, 0.5)])[0] == pytest.approx(path.length_m, rel=0.1)


def test_a_door_narrower_than_the_body_is_closed_and_a_wider_one_open():
    narrow = PathField(grid(wall_map(gap=(1.0, 1.45))), (0.5, 0.5))
    wide = PathField(grid(wall_map(gap=(1.0, 1.95))), (0.5, 0.5))
    # through the 0.9 m door the way is short; the 0.45 m gap is no way through
    assert wide.distance_to([(3.5, 1.5)])[0] < 4.0
    assert narrow.distance_to([(3.5, 1.5)])[0] > 5.0


def closed_wall_map():
    """4 x 4 x 0.7 m with a closed wall across the whole room at x = 2."""
    m = VoxelMap(0.1, 128, ((0, 0, 0), (4.0, 4.0, 0.7)))
    for _ in range(3):
        for z in np.arange(0.05, 0.7, 0.1):
            ys = np.arange(0.05, 4.0, 0.1)
            m.integrate(np.column_stack([np.full(len(ys), 2.05), ys, np.full(len(ys), z)]), [0.5, 2.0, z])
    return m


def test_no_path_is_a_result_not_an_error():
    m = closed_wall_map()
    field = PathField(grid(m), (0.5, 0.5))
    assert field.path_to((3.5, 0.5)) is None
    assert np.isinf(field.distance_to([(3.5, 0.5)])[0])
    assert field.path_to((2.05, 1.0)) is None                       # inside the wall
    assert field.path_to((9.0, 1.0)) is None                        # beyond the bounds
    assert field.swept_coverage([(3.5, 0.5)])[0] == 1.0


def test_a_goal_the_start_cannot_reach_is_answered_without_searching_all_it_can():
    m = closed_wall_map()
    field = PathField(grid(m), (0.5, 0.5))
    assert np.isinf(field.distance_to([(3.5, 0.5)])[0]) and field.settled_cells == 0
    assert np.isfinite(field.distance_to([(1.5, 3.5)])[0])        # its own side, searched as far as needed
    assert field.settled_cells < np.isfinite(field.distance).sum()


@pytest.mark.parametrize("radius", [0.0, 0.17, 0.3])
def test_points_near_a_reachable_goal_are_near_the_component_and_the_far_side_is_not(radius):
    field = PathField(grid(closed_wall_map()), (0.5, 0.5))
    rng = np.random.default_rng(4)
    goals = rng.uniform(-0.3, 4.3, (3000, 2))
    reached = goals[np.isfinite(field.distance_to(goals))]
    angle = rng.uniform(0, 2 * np.pi, len(reached))
    points = reached + radius * rng.uniform(0, 1, (len(reached), 1)) * np.column_stack([np.cos(angle), np.sin(angle)])
    assert len(reached) > 500 and field.reachable_near(points, radius).all()
    far = np.column_stack([rng.uniform(2.6, 4.5, 200), rng.uniform(-0.5, 4.5, 200)])   # beyond the closed wall
    assert not field.reachable_near(far, radius).any()


def test_a_way_kept_clear_may_be_crossed_but_holds_no_goal_not_even_the_start():
    g = grid(wall_map(), position=(0.5, 0.5))
    plain = PathField(g, (0.5, 0.5))
    way = (np.array([[0.5, 0.5], [0.5, 2.5]]), 0.3)                 # up through where the robot stands
    clear = PathField(g, (0.5, 0.5), keep_clear=[way])
    on, beside, across = (0.5, 1.5), (1.2, 1.5), (1.2, 0.5)
    assert np.isinf(clear.distance_to([on, (0.5, 0.5)])).all()
    assert np.isfinite(plain.distance_to([on, (0.5, 0.5)])).all()
    assert clear.distance_to([beside, across]).tolist() == plain.distance_to([beside, across]).tolist()
    assert clear.path_to(on) is None and clear.path_to(across) is not None


@pytest.mark.parametrize("start, goal", [((np.nan, 0.5), (1.0, 1.0)), ((0.5, 0.5), (np.inf, 1.0)),
                                         ((0.5,), (1.0, 1.0))])
def test_bad_positions_raise_a_clear_error(start, goal):
    g = grid(wall_map())
    with pytest.raises(ValueError, match="start|goal"):
        PathField(g, start).path_to(goal)


@pytest.mark.parametrize("position", [(np.nan, 0.5), (0.5, 0.5, 0.2)])
def test_a_bad_robot_position_is_named(position):
    with pytest.raises(ValueError, match=r"position must be a finite \(x, y\) position"):
        grid(wall_map(), position=position)


def test_a_start_off_the_grid_is_refused():
    with pytest.raises(ValueError, match="outside the planning grid"):
        PathField(grid(wall_map()), (7.0, 1.0))


def test_unknown_cells_are_traversable_or_blocked_by_parameter():
    m = VoxelMap(0.1, 128, ((0, 0, 0), (4.0, 4.0, 0.7)))                 # nothing observed
    optimistic = PathField(grid(m), (0.5, 0.5))
    cautious = PathField(grid(m, unknown="blocked"), (0.5, 0.5))
    assert np.isfinite(optimistic.distance_to([(3.5, 3.5)])[0])
    assert np.isinf(cautious.distance_to([(3.5, 3.5)])[0])
    with pytest.raises(ValueError, match="unknown cells"):
        grid(m, unknown="maybe")


def test_teammates_and_sonar_obstacles_block_cells_and_the_own_footprint_never_does():
    m = wall_map()
    # evidence inside the robot's own footprint (its own body, say) is ignored where it stands
    m.integrate(np.array([[0.55, 0.55, 0.3]] * 3), [0.05, 0.55, 0.3])
    here = grid(m, position=(0.55, 0.55))
    assert not here.obstacle[5, 5] and np.isfinite(PathField(here, (0.55, 0.55)).distance_to([(1.5, 1.5)])[0])
    mate = grid(m, obstacles=[Obstacle((1.0, 1.0), 0.205)])
    assert mate.obstacle[10, 10] and not np.isfinite(mate.cost[10, 10])
    sonar = grid(m, obstacles=[Obstacle((1.03, 1.53), 0.01)])          # smaller than a cell: its cell
    assert sonar.obstacle[10, 15]


def test_a_robot_closer_than_the_margin_to_an_obstacle_can_leave():
    m = wall_map()
    g = grid(m, position=(1.72, 1.0))                                   # 0.28 m from the wall's centres
    assert not np.isfinite(g.cost[17, 10]) or g.cost[17, 10] > 1.0
    field = PathField(g, (1.72, 1.0))
    assert np.isfinite(field.distance_to([(0.5, 1.0)])[0])
    assert np.isinf(field.distance_to([(1.75, 1.1)])[0])               # escape cells are no goals


def test_swept_coverage_is_the_worst_the_body_meets_on_the_way():
    m = wall_map()
    field = PathField(grid(m, position=(1.0, 1.5)), (1.0, 1.5))
    known = field.swept_coverage([(1.4, 1.5)])[0]
    assert known < 0.5                                                  # observed free all the way
    blank = VoxelMap(0.1, 128, ((0, 0, 0), (4.0, 4.0, 0.7)))
    assert PathField(grid(blank), (0.5, 0.5)).swept_coverage([(1.0, 1.0)])[0] == pytest.approx(0.5)


@pytest.mark.parametrize("evidence", ["per-ray", "per-scan"])
def test_an_obstacle_is_where_a_ray_returned_not_where_few_rays_passed(evidence):
    """One free observation leaves E[C] = 0.35, above per-ray's obstacle_coverage (1/4): without a
    return that is the prior's spread, no obstacle. A voxel rays ended in is one in either mode."""
    from entromap.sensor_model import SensorModel
    m = VoxelMap(0.1, 128, ((0, 0, 0), (4.0, 4.0, 0.7)), SensorModel(evidence=evidence))
    m.integrate(np.array([[3.05, 1.05, 0.25]]), [0.25, 1.05, 0.25])       # one ray along y = 1.05
    for _ in range(3):
        m.integrate(np.array([[2.05, 3.05, 0.25]]), [0.25, 3.05, 0.25])   # a return at (2.05, 3.05)
    crossed = m.expected_coverage([[1.55, 1.05, 0.25]])[0]
    assert crossed > m.model.obstacle_coverage or evidence == "per-scan"
    g = grid(m)
    assert not g.obstacle[5:30, 10].any()
    assert g.obstacle[20, 30]


@pytest.mark.parametrize("gap, open_", [((1.0, 1.9), True), ((1.0, 1.45), False)])
def test_a_fine_map_is_planned_on_cells_of_half_the_body_radius_and_keeps_its_doors(gap, open_):
    eps = 0.05
    m = VoxelMap(eps, 128, ((0, 0, 0), (4.0, 4.0, 0.7)))
    ys = np.arange(eps / 2, 3.0, eps)
    ys = ys[(ys < gap[0]) | (ys > gap[1])]
    for z in np.arange(0.125, 0.7, 0.1):
        for _ in range(3):
            for x0 in (0.025, 3.975):
                m.integrate(np.column_stack([np.full(len(ys), 2.025), ys, np.full(len(ys), z)]), [x0, 1.5, z])
    g = grid(m)
    assert g.cell_m == pytest.approx(0.1) and g.shape == (40, 40)
    assert g.obstacle[20, :10].all()                               # the wall, on the merged cells
    path = PathField(g, (0.5, 0.5)).path_to((3.5, 0.5))
    assert (path is not None and path.length_m < 6.0) == open_      # through the door, not round the wall


def test_the_body_fits_where_the_clearance_exceeds_its_reach_by_dilation_and_by_distance_transform():
    rng = np.random.default_rng(5)
    for share, eps in ((0.0005, 0.05), (0.02, 0.1), (0.005, 0.05)):
        m = VoxelMap(eps, 128, ((0, 0, 0), (7.0, 5.0, 0.7)))
        ends = rng.uniform((0, 0, 0.2), (7.0, 5.0, 0.5), (int(share * 7 * 5 / eps ** 2), 3))
        m.integrate(ends, (3.5, 2.5, 0.35))
        g = Traversability(m, RobotBody(), 0.1, 0.1)
        for limit in (0.0, g.cell_m, g.fit_m, 0.7):
            assert np.array_equal(g.clearance_above(limit), g.clearance > limit)
        assert np.array_equal(g.passable_cells, g.clearance > g.fit_m)
        assert g.passable_cells.any() and not g.passable_cells.all()


def test_a_disc_holds_the_cells_whose_centres_lie_within_its_radius():
    g = Traversability(VoxelMap(0.1, 128, ((0, 0, 0), (3.0, 2.0, 0.7))), RobotBody(), 0.1, 0.1)
    c = g.centres()
    for xy, r in (((1.23, 0.77), 0.3), ((0.0, 0.0), 0.45), ((2.95, 1.0), 1.2), ((-0.2, 1.0), 0.25)):
        assert np.array_equal(g.disc(xy, r), np.hypot(c[..., 0] - xy[0], c[..., 1] - xy[1]) <= r * (1 + 1e-9))
    assert not g.disc((9.0, 9.0), 0.3).any() and not g.disc((np.nan, 1.0), 0.3).any()


def _relaxed(cost, start):
    """Path costs (X, Y) in cells by relaxing every 8-connected move until none improves (Bellman-Ford):
    a move costs its length times the mean of the two cells' costs."""
    d = np.full(cost.shape, np.inf)
    d[start] = 0.0
    pad = np.pad(cost, 1, constant_values=np.inf)
    while True:
        dp = np.pad(d, 1, constant_values=np.inf)
        best = d.copy()
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                if di or dj:
                    src = (slice(1 + di, 1 + di + cost.shape[0]), slice(1 + dj, 1 + dj + cost.shape[1]))
                    best = np.minimum(best, dp[src] + np.hypot(di, dj) * 0.5 * (pad[src] + cost))
        if np.array_equal(best, d):
            return d
        d = best


def test_the_path_lengths_are_the_shortest_over_eight_connected_moves_on_a_grid_that_is_not_square():
    rng = np.random.default_rng(3)
    m = VoxelMap(0.1, 128, ((0, 0, 0), (5.3, 2.9, 0.7)))
    m.integrate(rng.uniform((0, 0, 0.2), (5.3, 2.9, 0.5), (40, 3)), (2.6, 1.4, 0.35))
    g = Traversability(m, RobotBody(), 0.1, 0.1, position=(2.6, 1.4))
    assert (g.cost > 1.0).any() and np.isfinite(g.cost).any() and not np.isfinite(g.cost).all()
    field = PathField(g, (2.6, 1.4))
    start = tuple(g.cells((2.6, 1.4))[0][0])
    cost = g.cost.copy()
    cost[start] = min(cost[start], 1.0)
    expected = _relaxed(cost, start) * g.cell_m
    assert np.array_equal(np.isfinite(field.distance), np.isfinite(expected))
    assert np.allclose(field.distance[np.isfinite(expected)], expected[np.isfinite(expected)], rtol=1e-12)
    far = np.unravel_index(np.argmax(np.where(np.isfinite(expected), expected, -1)), g.shape)
    goal = (np.array(far) + g.lo + 0.5) * g.cell_m
    path = field.path_to(goal)
    assert np.allclose(path.waypoints[[0, -1]], [(2.6, 1.4), goal])
    assert np.hypot(*(goal - (2.6, 1.4))) < path.length_m <= field.distance_to([goal])[0] + 1e-9


def scattered_map(seed=3):
    """8 x 6 x 0.7 m with obstacles returned at random and free rays to them."""
    rng = np.random.default_rng(seed)
    m = VoxelMap(0.1, 128, ((0, 0, 0), (8.0, 6.0, 0.7)))
    for _ in range(3):
        m.integrate(rng.uniform((0, 0, 0.2), (8.0, 6.0, 0.5), (30, 3)), (4.0, 3.0, 0.35))
    return m


@pytest.mark.parametrize("seed", range(3))
def test_a_field_asked_goal_by_goal_answers_as_the_whole_search_does(seed):
    g = grid(scattered_map(seed), position=(4.0, 3.0))
    rng = np.random.default_rng(seed)
    goals = [rng.uniform((0, 0), (8.0, 6.0), (n, 2)) for n in (1, 5, 40, 300)]
    whole = PathField(g, (4.0, 3.0))
    distance = whole.distance                                       # settles every cell first
    lazy = PathField(g, (4.0, 3.0))
    cell = np.argwhere((np.abs(distance - 0.5) < 0.1) & (g.cost == 1.0))[0]
    near = lazy.distance_to([(cell + g.lo + 0.5) * g.cell_m])
    assert near[0] == distance[tuple(cell)] and lazy.settled_cells < 0.1 * g.cost.size   # a near goal settles few cells
    for xy in goals + goals[::-1]:
        assert np.array_equal(lazy.swept_coverage(xy), whole.swept_coverage(xy))
        assert np.array_equal(lazy.distance_to(xy), whole.distance_to(xy))
        far = xy[np.argmax(np.where(np.isfinite(whole.distance_to(xy)), whole.distance_to(xy), -1))]
        a, b = lazy.path_to(far), whole.path_to(far)
        assert (a is None) == (b is None) and (a is None or np.array_equal(a.waypoints, b.waypoints))
    assert np.array_equal(lazy.distance, distance)
    reached = np.argwhere(np.isfinite(distance) & (g.cost == 1.0))
    for cell in reached[rng.choice(len(reached), 40, replace=False)]:      # the same way to anywhere
        goal = (cell + g.lo + 0.5) * g.cell_m
        assert np.array_equal(lazy.path_to(goal).waypoints, whole.path_to(goal).waypoints)


@pytest.mark.parametrize("seed", range(3))
def test_the_cells_a_robot_close_in_may_leave_by_are_those_the_whole_clearance_gives(seed):
    # the clearance is read in a window round the robot only: the escape cells must be the grid's
    from entromap.navigation.traversability import ESCAPE_COST
    m = scattered_map(seed)
    rng = np.random.default_rng(seed)
    obstacles = np.argwhere(grid(m, position=(4.0, 3.0)).obstacle)
    near_obstacles = (obstacles[rng.choice(len(obstacles), 25, replace=False)] + 0.5) * 0.1 + rng.uniform(-0.35, 0.35, (25, 2))
    near_walls = [(0.1, 0.1), (7.9, 0.2), (0.15, 5.9), (7.85, 5.85), (4.0, 0.1), (0.1, 3.0)]     # the bounds are walls
    escapes = 0
    for position in np.clip(np.vstack([near_obstacles, near_walls]), 0.05, (7.95, 5.95)):
        g = grid(m, position=position)
        here = tuple(g.cells(position)[0][0])
        fits = g.clearance > g.fit_m
        around = g.disc(position, g.reach_m) & ~fits & ~g.obstacle
        if around.any():
            around &= g.clearance >= g.clearance[here] - 0.5 * g.cell_m
        assert np.array_equal(g.cost == ESCAPE_COST, around)
        escapes += around.any()
    assert escapes > 5
