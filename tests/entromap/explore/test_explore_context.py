"""The selection context and its parts: values computed once, never assigned from outside; the
planner built by the caller and shared by the contexts derived from one."""
import ast
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from entromap import VoxelMap
from entromap.body import RobotBody
from entromap.explore import ExploreParams, Pose, SelectionContext, Teammate, select_viewpoint
from entromap.explore.frontier import view_frontier
from entromap.explore.planner import Planner, robot_planner
from entromap.navigation import Obstacle

from explore_maps import EPS, explore_columns

R, ALPHA = 1.0, 0.5
POSE = Pose([1.05, 1.05, 0.35])
PACKAGE = Path(__file__).resolve().parents[3] / "entromap"


def _parts(ctx):
    return {"context": ctx, "region": ctx.region, "neighbourhood": ctx.neighbourhood, "planner": ctx.planner,
            "team": ctx.team, "views": ctx.views, "make": ctx.make}


def test_no_value_of_a_context_or_its_parts_can_be_assigned(quadrant_map):
    mate = Teammate(Pose([1.6, 1.6, 0.35], yaw=np.pi), R, ALPHA)
    ctx = SelectionContext(quadrant_map, POSE, R, ALPHA, [mate])
    ctx.cone_sums(ctx.team_weights)                       # the cached values, computed
    assert ctx.path_field.distance.size and ctx.region.covered.any()
    for name, part in _parts(ctx).items():
        for attr in [a for a in vars(part)] + ["path_field", "entropy", "candidates"]:
            before = getattr(part, attr, None)
            with pytest.raises(AttributeError, match="not assigned"):
                setattr(part, attr, None)
            assert getattr(part, attr, None) is before, f"{name}.{attr} changed"


def test_nothing_in_the_package_writes_into_an_instance_dict_or_around_setattr():
    """Frozen stops ``ctx.x = ...``; these are the ways round it."""
    offenders = []
    for path in PACKAGE.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            stores = [t for t in getattr(node, "targets", [getattr(node, "target", None)]) if t is not None]
            if any(isinstance(t, ast.Subscript) and isinstance(t.value, ast.Attribute) and t.value.attr == "__dict__"
                   for t in stores):
                offenders.append(f"{path.relative_to(PACKAGE.parent)}:{node.lineno} writes __dict__")
            if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                    and node.func.attr == "__setattr__" and node.args
                    and not (isinstance(node.args[0], ast.Name) and node.args[0].id == "self")):
                offenders.append(f"{path.relative_to(PACKAGE.parent)}:{node.lineno} sets another object's attribute")
    assert not offenders, offenders


def test_a_widened_context_plans_with_the_same_planner_on_a_bounded_map(quadrant_map):
    ctx = SelectionContext(quadrant_map, POSE, R, ALPHA)
    wide = ctx.widened(5.0, replace(ctx.params, occlusion_aware=True))
    assert wide.planner is ctx.planner and wide.path_field is ctx.path_field
    assert wide.profiler is ctx.profiler and wide.region is not ctx.region and wide.region.blocked is not None


def test_an_unbounded_map_plans_over_each_contexts_own_box():
    m = explore_columns(VoxelMap(EPS, 128), [(i, j) for i in range(20) for j in range(20)])
    ctx = SelectionContext(m, POSE, R, ALPHA)
    assert ctx.widened(R).planner is ctx.planner               # the same box
    wide = ctx.widened(3.0)
    assert wide.planner is not ctx.planner
    assert all(np.array_equal(a, b) for a, b in zip(wide.planner.region, (wide.lo[:2], wide.hi[:2])))
    assert wide.path_field.grid.shape[0] > ctx.path_field.grid.shape[0]


def test_the_selection_plans_with_the_callers_planner(quadrant_map):
    """An obstacle known only to the caller's planner moves the choice as it does when given to the selection."""
    free = select_viewpoint(quadrant_map, POSE, R, ALPHA, strategy="coordinated")
    base = free.path.waypoints[-1]
    wall = [Obstacle(tuple(base), 0.3)]
    planner = robot_planner(quadrant_map, POSE, ExploreParams(), RobotBody(), obstacles=wall)
    walled = select_viewpoint(quadrant_map, POSE, R, ALPHA, strategy="coordinated", planner=planner)
    assert not np.allclose(walled.position, free.position)
    same = select_viewpoint(quadrant_map, POSE, R, ALPHA, strategy="coordinated", obstacles=wall)
    assert np.allclose(walled.position, same.position) and walled.yaw == pytest.approx(same.yaw)
    ctx = SelectionContext(quadrant_map, POSE, R, ALPHA, planner=planner)
    assert ctx.planner is planner and view_frontier(ctx, coordinate=False) is not None


def test_a_planner_for_other_navigation_parameters_is_refused(quadrant_map):
    planner = robot_planner(quadrant_map, POSE, ExploreParams(standoff_m=0.0))
    with pytest.raises(ValueError, match="navigation parameters"):
        SelectionContext(quadrant_map, POSE, R, ALPHA, params=ExploreParams(), planner=planner)
    with pytest.raises(TypeError, match="planner"):
        SelectionContext(quadrant_map, POSE, R, ALPHA, planner="planned")
    assert isinstance(robot_planner(quadrant_map, POSE, ExploreParams()), Planner)


def test_a_views_base_is_the_goal_the_selection_found_a_way_to_bit_for_bit(quadrant_map):
    # A base on a cell boundary (a gaze at 60 degrees puts it half a cell from a voxel centre) rounded
    # another way lands in the next cell, where the way found may not lead: a view chosen, no path.
    ctx = SelectionContext(quadrant_map, POSE, R, ALPHA)
    angles = np.radians(np.arange(0, 360, 30))
    fan = np.stack([np.cos(angles), np.sin(angles), np.zeros_like(angles)], axis=1)
    which = np.repeat(np.arange(len(ctx.candidates.index)), len(fan))
    gaze = np.tile(fan, (len(ctx.candidates.index), 1))
    goals, travel = ctx.base_goals(which, gaze), ctx.travel(which, gaze)
    for i, g, goal, way in zip(which, gaze, goals, travel):
        vp = ctx.viewpoint(int(i), 0.0, {}, gaze=g)
        assert (vp.path is not None) == np.isfinite(way)
        if vp.path is not None:
            assert vp.path.waypoints[-1].tobytes() == goal.tobytes()
