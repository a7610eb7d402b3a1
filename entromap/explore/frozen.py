"""Parts of a selection whose attributes are set once, at construction, or computed on demand.

A selection's values (the map's arrays over the region, the planner's distances, the cones, the
team's terms) are :func:`functools.cached_property` results, written once into the instance by the
property itself. Assigning them from outside (one context's planned field into another, say) would
let two values of one quantity disagree, so :class:`Frozen` refuses every assignment; a derived
object (:meth:`SelectionContext.widened`, :meth:`Planner.over`) is the way to change one.
"""
from __future__ import annotations


class Frozen:
    """Refuses attribute assignment and deletion; ``__init__`` sets its attributes with :meth:`_set`."""

    def __setattr__(self, name: str, value) -> None:
        raise AttributeError(f"{type(self).__name__}.{name} is set at construction or computed, not assigned")

    def __delattr__(self, name: str) -> None:
        raise AttributeError(f"{type(self).__name__}.{name} is set at construction or computed, not deleted")

    def _set(self, **values) -> None:
        for name, value in values.items():
            object.__setattr__(self, name, value)


class Part:
    """A read-only attribute that is the same-named attribute of one of the owner's parts."""

    def __init__(self, part: str):
        self.part = part

    def __set_name__(self, owner, name: str) -> None:
        self.name = name

    def __get__(self, obj, owner=None):
        return self if obj is None else getattr(getattr(obj, self.part), self.name)
