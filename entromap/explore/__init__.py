"""Entropy-gradient exploration with mutual-information coordination (paper §V, eqs. 12-33).

The entry point is :func:`select_viewpoint`; each equation lives in its own
module (``visibility``, ``mutual_information``, ``plane``, ``gradient``,
``nonredundancy``, ``reachability``, ``interference``, ``cost``,
``selection``) and :mod:`entromap.explore.useful` chooses the measurements
worth sharing. :mod:`entromap.explore.registry` names every strategy:
:mod:`entromap.explore.baselines` holds the strategies from the field the paper's are
compared with, :mod:`entromap.explore.partition` a team coordinated by a geodesic partition of
the floor, :mod:`entromap.explore.assignment` one whose robots are assigned distinct regions of
views on path cost, :mod:`entromap.explore.minpos` one whose robots take the views fewest teammates
reach sooner, :mod:`entromap.explore.routes` λ over what the teammates will see along their ways.

The names below are imported on first use, so that the registry's names (the command line's
choices) are read without the compiled kernels.
"""
from entromap.lazy import lazy_names

__all__ = ["Pose", "ExploreParams", "Teammate", "select_viewpoint", "Viewpoint", "STRATEGIES",
           "register_strategy", "SelectionContext", "utility", "gradient_field", "select_useful",
           "MeasurementBatch"]
__getattr__, __dir__ = lazy_names(__name__, {
    "Pose": "entromap.pose", "ExploreParams": "entromap.explore.params", "Teammate": "entromap.explore.team",
    "select_viewpoint": "entromap.explore.selection", "Viewpoint": "entromap.explore.viewpoint",
    "STRATEGIES": "entromap.explore.registry", "register_strategy": "entromap.explore.registry",
    "SelectionContext": "entromap.explore.context", "utility": "entromap.explore.selection",
    "gradient_field": "entromap.explore.gradient", "select_useful": "entromap.explore.useful",
    "MeasurementBatch": "entromap.explore.useful"})
