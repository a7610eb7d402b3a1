"""Parameters of the exploration method (paper §V-C), with units and justified defaults."""
from __future__ import annotations

from dataclasses import dataclass

from entromap.navigation.traversability import UNKNOWN_CELLS
from entromap.validate import flag, integer, non_negative, number, one_of, positive

PLANES = ("level", "sensor")
PATHS = ("planned", "straight")
FRONTIER_VIEWS = ("compete", "fallback")
VISIBLE_REGIONS = ("cone", "frustum")


@dataclass(frozen=True)
class ExploreParams:
    """Everything the viewpoint selection (eqs. 24-33) can be tuned with.

    The defaults suit the paper's setting (Scout robots, ε = 0.1 m, b = 128,
    r ≈ 2 m, α ≈ 0.5 rad, a 0.7 m high volume) and this project's sensor model
    with its default per-ray evidence, under which one scan gives an unexplored voxel
    up to four observations and lowers its entropy by 1.09 bits (7 → 5.91), so a
    frontier seen once has a gradient (eq. 27) of 0.11; per-scan evidence (one
    observation a scan, 7 → 6.78 bits, gradient 0.022) needs the κ given below.
    """

    xi_bits: float = 2000.0
    """ξ of eq. (29), bits. A view of r = 2 m, α = 0.5 rad holds ~1000-1250 voxels of a
    0.7 m high lab at ε = 0.1 m, ~7000-8700 bits while unexplored: sharing a fifth of
    it with teammates halves the utility, sharing half of it leaves a sixth. The
    evidence mode does not move this: I (eq. 9) sums the entropy of the shared voxels,
    7 bits each while unexplored in either mode, and a teammate's scan takes the same
    share of a shared view's gain whatever one scan is worth. (Once observed, a view
    holds fewer bits per voxel under per-ray evidence, 5.9 after one scan against 6.8,
    so λ penalises overlap in explored space somewhat less.)"""

    kappa: float = 0.025
    """κ of eq. (33), cost sensitivity (utility per unit of ϑ). With the default per-ray
    evidence one scan gives an unexplored voxel ``max_rays_per_voxel`` = 4 observations,
    7 → 5.91 bits, so a frontier seen in one scan beside unexplored space has a gradient
    of (7 − 5.91) / (√2 · 7) = 0.11 (eq. 27); behind an unexplored voxel (ρ = 0.5) its
    utility is 0.055, and travelling the whole range r (ϑ = 1, eq. 32) costs under half
    that, so cost breaks ties between similar frontiers but never vetoes one within
    reach. Under per-scan evidence (one observation a scan, 7 → 6.78 bits, a gradient
    of 0.022) the same rule gives κ = 0.005."""

    ground_clearance: float = 0.1
    """Height above the floor below which voxels do not obstruct the robot's body, m.
    The floor itself is mapped as covered (with stereo noise of a few cm); 0.1 m
    leaves out one voxel layer at ε = 0.1 m and two at 0.05 m."""

    plane: str = "level"
    """The sensor's motion plane Γ (eq. 22). ``"level"``: spanned by the platform's
    axes on a level floor (eqs. 13, 21 at zero pitch and roll), so a sensor tilted
    towards the floor tilts its view, not the plane it moves in (a ground robot).
    ``"sensor"``: spanned by the sensor's own p̂ and q̂, eq. (22) read literally."""

    gaze_directions: int = 72
    """Number of gaze directions in Γ for which candidate visible regions (eq. 15)
    are tabulated; a candidate's view is taken at the nearest one, off by at most
    π/72 = 2.5°, small beside α."""

    occlusion_aware: bool = False
    """Beyond the paper: a voxel counts as visible only if the ray from the viewpoint
    reaches it without crossing a voxel that is probably covered."""

    visible_region: str = "cone"
    """What a view holds. ``"cone"``: eq. (12)'s V(r, α), the paper's, of half-angle α̂ (eq. 14) round
    the gaze. ``"frustum"`` (beyond the paper): the camera's pinhole frustum within range r (its
    horizontal and vertical half fields, :class:`entromap.body.RobotBody`) inside that cone. The cone
    reaches higher and lower than the camera's vertical field, so a view counts the floor at the
    robot's feet and the top of the room, which the camera never sees from there, and the last
    unobserved voxels draw the robots to views that cannot show them. The view-scoring baselines
    see the frustum (:func:`~entromap.explore.baselines.rebuilt`)."""

    occlusion_threshold: float | None = None
    """E[C] above which a voxel hides what lies behind it (occlusion-aware mode); None: the
    voxels believed covered (:meth:`entromap.VoxelMap.observed_covered`, the rule the
    planner's obstacles and the lines of sight to the frontier follow)."""

    utility_cost_beta: float = 1.0
    """β of the ``utility-reduction`` baseline (Burgard et al.): weight of the travel cost
    ϑ (eq. 32, in [0, 1]) against a target's utility (the unobserved share of a whole
    view, in [0, 1]); 1 weighs the two normalised terms equally."""

    coverage_gazes: int = 12
    """Gaze directions, evenly spread in Γ, at which the ``coverage`` baseline scores each
    candidate: 30° apart, under the α ≈ 0.5 rad half-angle of a view, so every
    direction lies inside one of the cones tried."""

    standoff_m: float = 0.1
    """The straight path to a target (ρ, eq. 30) is checked with a body this much wider
    than the body's radius (:class:`entromap.body.RobotBody`), m. The platform stops short of obstacles (the Scout's
    sonars, 0.15 m) and its base stands behind the sensor (0.1 m), so a path that
    clears the body by less may end short of its target, and a strategy that cannot
    remember would send the robot there again; 0.1 m still lets a 0.41 m robot through
    a 0.61 m gap."""

    coverage_min_share: float = 0.05
    """The ``coverage`` baseline ignores views whose unobserved voxels fill less than this
    share of a whole cone (eq. 12). The cone, of half-angle α̂ = the frustum's corner
    (eq. 14), reaches higher and lower than the camera's vertical field, so the last few
    unobserved voxels near a viewpoint stay unseen however often it looks."""

    information_min_share: float = 0.05
    """The information strategies (``information-gain``, ``information-rate`` and the methods built on
    them) ignore views whose expected entropy drop is less than this share of a whole cone's of
    unobserved voxels: N_Γ's views then give way to all Γ's, and those to eq. (33)'s gradient. With
    per-ray evidence a voxel observed a hundred times still drops a little with each scan, so below
    the default the robots refine the map near where they stand rather than look farther: the
    stereo lab's entropy falls faster, and a large world's last unobserved voxels are found later."""

    refine_near: bool = True
    """Beyond the paper: once no view anywhere shows ``information_min_share`` of a cone's worth,
    ``information-rate`` (and the methods built on it) takes the best view in N_Γ(x, r) that lowers the
    entropy at all, per second of its cycle, before eq. (33)'s gradient: per-ray evidence keeps
    sharpening voxels observed hundreds of times, and the gradient in Γ no longer points to where a
    scan takes most. False: eq. (33) at once, as before this parameter."""

    rate_distance_m: float = 0.9
    """The drive, m, that takes as long as one acquisition (the ``information-rate`` strategy):
    0.9 m for a platform at 0.3 m/s taking 3 s a batch."""

    non_interference: bool = True
    """Ablation switch: False sets η (eq. 31) to 1 in the coordinated selections (eq. 33's and the
    view-scoring baselines'), keeping λ and the teammates' bodies in ρ, to measure what the
    interference term costs or gains."""

    path: str = "planned"
    """How reachability ρ (eq. 30) and cost ϑ (eq. 32) see the way to a candidate. ``"planned"``
    (beyond the paper): along the path the robot's planner finds over its own map
    (:mod:`entromap.navigation`), ρ over the voxels the body sweeps on it and ϑ with its length,
    so a viewpoint behind an obstacle is reachable around it. ``"straight"``: the paper's
    literal straight line from the robot to the candidate."""

    frontier_views: str = "compete"
    """When the paper's methods look beyond N_Γ(x, r) for a view of the 3-D frontier anywhere in
    the map (:func:`entromap.explore.frontier.view_frontier`): ``"compete"`` (beyond the paper),
    whenever its utility beats eq. (33)'s best, so the robot goes to unexplored rooms while
    refining near it pays less; ``"fallback"``, only when eq. (33) finds no candidate of
    positive utility (the paper's N_Γ(x, r), widened only when it is exhausted)."""

    unknown_cells: str = "traversable"
    """Planner: floor cells with no observed voxel in the body's height band are ``"traversable"``
    (optimistic: the path is replanned every cycle as the map fills) or ``"blocked"``."""

    obstacle_returns: int = 1
    """Planner: how many rays must have returned from a voxel of the body's height band for it
    to obstruct the body (1: any believed covered voxel). A robot that finds nothing to do tries
    again with 2 (:meth:`entromap.agent.SurveyController.select_next`): a single noisy return may
    close a gap no view of the camera can clear."""

    def __post_init__(self):
        one_of("ExploreParams.path", self.path, PATHS)
        one_of("ExploreParams.frontier_views", self.frontier_views, FRONTIER_VIEWS)
        one_of("ExploreParams.unknown_cells", self.unknown_cells, UNKNOWN_CELLS)
        flag("ExploreParams.non_interference", self.non_interference)
        positive("ExploreParams.xi_bits", self.xi_bits)
        positive("ExploreParams.rate_distance_m", self.rate_distance_m)
        for name in ("kappa", "ground_clearance", "utility_cost_beta", "standoff_m"):
            non_negative(f"ExploreParams.{name}", getattr(self, name))
        one_of("ExploreParams.plane", self.plane, PLANES)
        integer("ExploreParams.gaze_directions", self.gaze_directions, 8, 1440)
        number("ExploreParams.coverage_min_share", self.coverage_min_share, 0, 1, hi_open=True)
        number("ExploreParams.information_min_share", self.information_min_share, 0, 1, hi_open=True)
        integer("ExploreParams.coverage_gazes", self.coverage_gazes, 1, self.gaze_directions)
        integer("ExploreParams.obstacle_returns", self.obstacle_returns, 1)
        flag("ExploreParams.occlusion_aware", self.occlusion_aware)
        flag("ExploreParams.refine_near", self.refine_near)
        one_of("ExploreParams.visible_region", self.visible_region, VISIBLE_REGIONS)
        if self.occlusion_threshold is not None:
            number("ExploreParams.occlusion_threshold", self.occlusion_threshold, 0, 1, lo_open=True, hi_open=True)

