"""Entropy-gradient exploration with mutual-information coordination (paper §V, eqs. 12-33).

The entry point is :func:`select_viewpoint`; each equation lives in its own
module (``visibility``, ``mutual_information``, ``plane``, ``gradient``,
``nonredundancy``, ``reachability``, ``interference``, ``cost``,
``selection``) and :mod:`entromap.explore.useful` chooses the measurements
worth sharing. :mod:`entromap.explore.baselines` registers the strategies
from the field the paper's are compared with, and :mod:`entromap.explore.partition` a team
coordinated by a geodesic partition of the floor, :mod:`entromap.explore.assignment` one
whose robots are assigned distinct regions of views on path cost, :mod:`entromap.explore.minpos`
one whose robots take the views fewest teammates reach sooner, :mod:`entromap.explore.routes`
λ over what the teammates will see along their ways.
"""
from entromap.explore.context import SelectionContext
from entromap.explore.gradient import gradient_field
from entromap.explore.params import ExploreParams
from entromap.explore.selection import STRATEGIES, register_strategy, select_viewpoint, utility
from entromap.explore import baselines  # noqa: F401  (registers the baseline strategies)
from entromap.explore import partition  # noqa: F401  (registers the partitioned team)
from entromap.explore import assignment  # noqa: F401  (registers the team assigned views on path cost)
from entromap.explore import minpos  # noqa: F401  (registers the team fanned out by MinPos ranks)
from entromap.explore import routes  # noqa: F401  (registers λ over the teammates' ways)
from entromap.explore.team import Teammate
from entromap.explore.useful import MeasurementBatch, select_useful
from entromap.explore.viewpoint import Viewpoint
from entromap.pose import Pose

__all__ = ["Pose", "ExploreParams", "Teammate", "select_viewpoint", "Viewpoint", "STRATEGIES",
           "register_strategy", "SelectionContext", "utility", "gradient_field", "select_useful",
           "MeasurementBatch"]
