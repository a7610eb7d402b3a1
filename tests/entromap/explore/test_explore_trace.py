"""The selection trace: the terms a choice was made by, its runner-up, and why nothing was chosen."""
import numpy as np
import pytest

from entromap import VoxelMap
from entromap.explore import ExploreParams, Pose, SelectionContext, Teammate, select_viewpoint, utility
from entromap.explore import selection
from entromap.explore.nonredundancy import non_redundancy
from entromap.explore.trace import BASELINE, EQ33, FRONTIER, NOTHING, SELECTION_COLUMNS, SelectionTrace

R, ALPHA = 2.0, 0.5
EQ33_ONLY = ExploreParams(frontier_views="fallback")
POSE = Pose([1.05, 1.05, 0.35], yaw=np.pi / 4)


def _mate(m):
    """A teammate announcing a view of the x = 2 frontier, so that λ and η matter."""
    return Teammate(Pose([1.95, 1.05, 0.35], yaw=0.0), R, ALPHA, 0.205, np.array([1.7, 1.05]))


def _every_utility(m, mates, params, coordinate):
    """Eq. (33)'s argument at every reachable candidate, best first, by brute force over the context's terms
    (without ``coordinate``, λ = η = 1: the uncoordinated method)."""
    ctx = SelectionContext(m, POSE, R, ALPHA, mates, params)
    ok = np.flatnonzero(np.isfinite(ctx.cost))
    rho = ctx.reachability(ok, teammates=coordinate)
    sums, flags, _ = ctx.cone_sums(ctx.team_weights, ok)
    lam = non_redundancy(sums[:, 0], params.xi_bits) if coordinate else np.ones(len(ok))
    eta = ctx.interference(flags, ok) if coordinate else np.ones(len(ok))
    return np.sort(utility(ctx.gradient.magnitude[ok], lam, rho, eta, ctx.cost[ok], params.kappa))[::-1]


@pytest.mark.parametrize("strategy, chunk", [("coordinated", 128), ("coordinated", 1), ("uncoordinated", 128)])
def test_eq33_trace_holds_the_chosen_terms_and_the_exact_runner_up(quadrant_map, strategy, chunk, monkeypatch):
    """Chunks of one candidate make the branch and bound stop as early as it can: the runner-up must
    still be the true second (the search goes on, when tracing, until no bound beats it)."""
    monkeypatch.setattr(selection, "_CHUNK", chunk)
    mates = [_mate(quadrant_map)]
    trace = SelectionTrace()
    vp = select_viewpoint(quadrant_map, POSE, R, ALPHA, mates, params=EQ33_ONLY, strategy=strategy, trace=trace)
    untraced = select_viewpoint(quadrant_map, POSE, R, ALPHA, mates, params=EQ33_ONLY, strategy=strategy)
    assert np.array_equal(vp.position, untraced.position) and vp.utility == untraced.utility   # tracing changes nothing
    assert trace.chosen is vp and trace.source == EQ33 and trace.reason == "" and trace.strategy == strategy
    t = vp.terms
    assert vp.utility == pytest.approx(t["gradient"] * t["lambda"] * t["rho"] * t["eta"]
                                       - EQ33_ONLY.kappa * t["cost"], rel=1e-12, abs=0)
    every = _every_utility(quadrant_map, mates, EQ33_ONLY, strategy == "coordinated")
    assert every[1] > 0                                          # a positive runner-up: the search must find it
    assert vp.utility == pytest.approx(every[0], rel=1e-12)
    assert trace.runner_up.source == EQ33 and trace.runner_up.utility == pytest.approx(every[1], rel=1e-12)
    assert trace.runner_up.position != tuple(vp.position) or trace.runner_up.yaw != vp.yaw
    assert 0 < t["lambda"] <= 1 and 0 < t["eta"] <= 1


def test_the_row_has_every_column_and_reproduces_the_utility(quadrant_map):
    trace = SelectionTrace()
    vp = select_viewpoint(quadrant_map, POSE, R, ALPHA, [_mate(quadrant_map)], params=EQ33_ONLY, trace=trace, strategy="coordinated")
    row = dict(zip(SELECTION_COLUMNS, trace.row(12.5, 1)))
    assert len(trace.row(12.5, 1)) == len(SELECTION_COLUMNS)
    assert row["time_s"] == 12.5 and row["robot"] == 1 and row["source"] == EQ33
    assert (row["candidate_x"], row["candidate_y"], row["candidate_z"]) == tuple(vp.position)
    assert row["candidate_yaw"] == vp.yaw
    assert row["utility"] == row["gradient"] * row["lambda"] * row["rho"] * row["eta"] - EQ33_ONLY.kappa * row["cost"]
    assert row["runner_up_utility"] <= row["utility"] and row["runner_up_source"] == EQ33
    assert "mutual_information=" in row["other_terms"] and "planning_ms" not in row["other_terms"]


def test_a_view_of_the_frontier_that_wins_names_the_eq33_choice_it_beat(half_map):
    """By default the paper's strategies let the view of the frontier anywhere compete with eq. (33)."""
    pose = Pose([1.05, 1.25, 0.35], yaw=np.pi, pitch=0.2)
    trace = SelectionTrace()
    vp = select_viewpoint(half_map, pose, R, ALPHA, params=ExploreParams(), trace=trace, strategy="coordinated")
    eq33 = select_viewpoint(half_map, pose, R, ALPHA, params=EQ33_ONLY, strategy="coordinated")
    assert trace.chosen is vp
    if trace.source == FRONTIER:
        assert trace.runner_up.source in (EQ33, FRONTIER) and trace.runner_up.utility >= eq33.utility
        assert vp.utility > eq33.utility and vp.terms["fallback"] == 1.0
    else:
        assert trace.source == EQ33 and vp.utility == eq33.utility
    assert trace.runner_up.utility <= vp.utility


@pytest.mark.parametrize("strategy", ["nearest-frontier", "utility-reduction", "coverage"])
def test_baselines_fill_what_they_have(quadrant_map, strategy):
    trace = SelectionTrace()
    vp = select_viewpoint(quadrant_map, POSE, R, ALPHA, [_mate(quadrant_map)], strategy=strategy, trace=trace)
    row = dict(zip(SELECTION_COLUMNS, trace.row(0.0, 0)))
    assert trace.source == BASELINE and row["utility"] == vp.utility
    assert row["rho"] is not None and row["cost"] is not None and row["gradient"] is None
    assert (row["lambda"] is None) == (strategy != "coverage")
    assert row["runner_up_utility"] <= row["utility"] and row["runner_up_source"] == BASELINE


def test_an_empty_selection_says_why_and_a_reused_trace_forgets(quadrant_map):
    blank = VoxelMap(0.1, 128, ((0, 0, 0), (2.0, 2.0, 0.7)))     # a flat prior: nothing anywhere
    trace = SelectionTrace()
    assert select_viewpoint(quadrant_map, POSE, R, ALPHA, trace=trace, strategy="coordinated") is not None
    assert select_viewpoint(blank, POSE, R, ALPHA, trace=trace, strategy="coordinated") is None
    row = dict(zip(SELECTION_COLUMNS, trace.row(3.0, 0)))
    assert row["reason"] == NOTHING and row["utility"] is None and row["candidate_x"] is None
    assert row["runner_up_utility"] is None and row["source"] == "" and row["strategy"] == "coordinated"


def test_trace_must_be_a_selection_trace(quadrant_map):
    with pytest.raises(TypeError, match="trace must be an instance of SelectionTrace, got list"):
        select_viewpoint(quadrant_map, POSE, R, ALPHA, trace=[], strategy="coordinated")
