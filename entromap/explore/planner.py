"""The robot's planner over its own map, as a selection uses it (explore_lite's costmap client).

Built by the selection's caller (:func:`~entromap.explore.selection.select_viewpoint`, the survey
controller) and handed to the :class:`~entromap.explore.context.SelectionContext`: the traversability
grid (:mod:`entromap.navigation`) with the obstacles the robot knows of, and the geodesic distances
from where its base stands.
"""
from __future__ import annotations

from functools import cached_property

import numpy as np

from entromap.body import RobotBody
from entromap.explore.frozen import Frozen
from entromap.explore.params import ExploreParams
from entromap.explore.profile import Profiler, timed
from entromap.explore.team_region import TEAM_TERMS, check_team
from entromap.navigation import Obstacle, PathField, Traversability
from entromap.pose import Pose
from entromap.validate import check_instance

NAVIGATION_PARAMS = ("standoff_m", "ground_clearance", "unknown_cells", "obstacle_returns")
"""The fields of :class:`~entromap.explore.params.ExploreParams` the planner reads."""


class Planner(Frozen):
    """Geodesic distances over robot ``body``'s traversability grid of map ``m`` from a base at ``start`` (2,).

    ``obstacles`` are those the robot knows of beyond its map (what its sonars stopped it at, say);
    ``team_discs`` the teammates' bodies, which the path field avoids too. ``region`` is the box of
    voxel columns planned over (None: the map's bounds; an unbounded map's context gives its own,
    :meth:`over`). ``keep_clear``: ways the base may cross but not stop on (:class:`PathField`'s),
    the ways teammates asked it to keep clear of.
    """

    def __init__(self, m, body: RobotBody, params: ExploreParams, start, obstacles=(), team_discs=(), region=None,
                 profiler: Profiler | None = None, keep_clear=()):
        check_instance("body", body, RobotBody)
        check_instance("params", params, ExploreParams)
        obstacles, team_discs = list(obstacles), list(team_discs)
        for j, o in enumerate(obstacles):
            check_instance(f"obstacles[{j}]", o, Obstacle)
        self._set(map=m, body=body, params=params, start=np.asarray(start, dtype=np.float64),
                  obstacles=obstacles, team_discs=team_discs, region=region,
                  profiler=Profiler() if profiler is None else profiler, keep_clear=list(keep_clear))

    def over(self, region) -> "Planner":
        """This planner over the box of voxel columns ``region`` (None: the bounds): itself when that is
        the box it plans over already."""
        same = self.region is not None and all(np.array_equal(a, b) for a, b in zip(region or (), self.region))
        if region is None or same:
            return self
        return Planner(self.map, self.body, self.params, self.start, self.obstacles, self.team_discs, region,
                       self.profiler, self.keep_clear)

    def plans_with(self, params) -> bool:
        """Whether ``params`` (ExploreParams) have the navigation fields this planner was built with."""
        return all(getattr(params, f) == getattr(self.params, f) for f in NAVIGATION_PARAMS)

    @cached_property
    @timed
    def path_field(self) -> PathField:
        """Geodesic distances from the robot's base, keeping out of :attr:`obstacles` and :attr:`team_discs`."""
        return self.field_from(self.start, self.traversability(self.team_discs + self.obstacles), self.keep_clear)

    def traversability(self, obstacles) -> Traversability:
        """The robot's traversability grid over its own map with ``obstacles``."""
        p = self.params
        return Traversability(self.map, self.body, p.standoff_m, p.ground_clearance, position=self.start,
                              region=self.region, unknown=p.unknown_cells, obstacles=obstacles,
                              min_returns=p.obstacle_returns)

    @staticmethod
    def field_from(start, grid: Traversability, keep_clear=()) -> PathField:
        """Geodesic distances over ``grid`` from a base at ``start``, with no goals on the ways
        ``keep_clear``; a base beyond the grid plans from the nearest cell."""
        if not grid.cells(start)[1][0]:
            start = np.clip(start, (grid.lo + 0.5) * grid.cell_m, (grid.lo + np.array(grid.shape) - 0.5) * grid.cell_m)
        return PathField(grid, start, keep_clear)


def teammate_discs(body: RobotBody, teammates) -> list[Obstacle]:
    """The teammates' bodies as obstacles: where each stood as it announced, and where it said it
    was going (its base behind the announced sensor pose)."""
    discs = []
    for t in teammates:
        target = body.base_of(t.pose.position, t.pose.yaw)
        discs += [Obstacle(tuple(t.position), t.body_radius), Obstacle(tuple(target), t.body_radius)]
    return discs


def robot_planner(m, pose: Pose, params: ExploreParams, body: RobotBody | None = None, teammates=(), obstacles=(),
                  avoid_teammates: bool = True, team_terms=TEAM_TERMS, profiler: Profiler | None = None,
                  keep_clear=()) -> Planner:
    """The planner of a robot whose sensor is at ``pose``: from its base, round ``obstacles`` and, when
    ``avoid_teammates`` and ρ sees the teammates (``team_terms``), round the teammates' bodies; its
    base stops on none of the ways ``keep_clear`` (:class:`~entromap.navigation.PathField`'s)."""
    check_instance("pose", pose, Pose)
    teammates, team_terms = check_team(teammates, team_terms)
    body = RobotBody() if body is None else body
    check_instance("body", body, RobotBody)
    discs = teammate_discs(body, teammates) if avoid_teammates and "rho" in team_terms else []
    return Planner(m, body, params, body.base_of(pose.position, pose.yaw), obstacles, discs, profiler=profiler,
                   keep_clear=keep_clear)
