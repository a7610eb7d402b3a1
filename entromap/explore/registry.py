"""The strategy registry: each strategy's name, whether it heeds the teammates, and where its code lives.

The shipped strategies are declared here as data, so their names (the command line's choices, a
config's check) are known without importing their code and its compiled kernels; a strategy's
function, ``name`` with ``_`` for ``-`` in the module declared for it, is imported when it is first
looked up in :data:`STRATEGIES`. Other strategies plug in with :func:`register_strategy`.
"""
from __future__ import annotations

import importlib
from collections.abc import Callable, Iterator, MutableMapping
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from entromap.explore.context import SelectionContext
    from entromap.explore.viewpoint import Viewpoint

Strategy = Callable[["SelectionContext"], "Viewpoint | None"]

DEFAULT_STRATEGY = "information-rate"
"""The strategy of a robot (and a mission) that names none; the paper's own is ``"coordinated"``."""
TEAM_AWARE: set[str] = set()
"""Strategies that leave teammates' announced views to them (their fallback does too)."""
EQ33_STRATEGIES: set[str] = set()
"""Strategies of eq. (33)'s utility, which the views of the frontier anywhere compete with."""


class _Registry(MutableMapping):
    """Strategy name -> function, in the order declared or registered; a declared strategy's module
    is imported on its first look-up."""

    def __init__(self):
        self._modules: dict[str, str | None] = {}
        self._functions: dict[str, Strategy] = {}

    def declare(self, name: str, module: str) -> None:
        self._modules[name] = module

    def __getitem__(self, name: str) -> Strategy:
        if name not in self._functions:
            module = self._modules[name]            # KeyError for an unknown name
            self._functions[name] = getattr(importlib.import_module(module), name.replace("-", "_"))
        return self._functions[name]

    def __setitem__(self, name: str, fn: Strategy) -> None:
        self._modules[name], self._functions[name] = None, fn          # registered: already imported

    def __delitem__(self, name: str) -> None:
        del self._modules[name]
        self._functions.pop(name, None)
        TEAM_AWARE.discard(name)
        EQ33_STRATEGIES.discard(name)

    def __contains__(self, name: object) -> bool:
        return name in self._modules                # without importing the strategy

    def __iter__(self) -> Iterator[str]:
        return iter(self._modules)

    def __len__(self) -> int:
        return len(self._modules)


STRATEGIES: MutableMapping[str, Strategy] = _Registry()
"""Every strategy by name; :func:`entromap.explore.select_viewpoint` calls ``STRATEGIES[name](context)``."""


def _add(name: str, team_aware: bool, eq33: bool, module: str | None = None, fn: Strategy | None = None) -> None:
    if name in STRATEGIES:
        raise ValueError(f"strategy {name!r} is already registered")
    if fn is None:
        STRATEGIES.declare(name, module)
    else:
        STRATEGIES[name] = fn
    if team_aware:
        TEAM_AWARE.add(name)
    if eq33:
        EQ33_STRATEGIES.add(name)


def register_strategy(name: str, team_aware: bool = True, eq33: bool = False) -> Callable[[Strategy], Strategy]:
    """Decorator registering ``fn(context) -> Viewpoint | None`` as strategy ``name``; ``team_aware``
    when it takes the teammates' announced views into account (see :data:`TEAM_AWARE`), ``eq33``
    when its utility is eq. (33)'s (see :data:`EQ33_STRATEGIES`)."""
    if not isinstance(name, str) or not name:
        raise ValueError(f"strategy name must be a non-empty string, got {name!r}")

    def decorate(fn: Strategy) -> Strategy:
        _add(name, team_aware, eq33, fn=fn)
        return fn
    return decorate


def _declare(name: str, module: str, team_aware: bool = True, eq33: bool = False) -> None:
    """Strategy ``name`` is the function ``name.replace('-', '_')`` of ``entromap.explore.<module>``."""
    _add(name, team_aware, eq33, module=f"entromap.explore.{module}")


def _twins(name: str, module: str, eq33: bool = False, twin: str | None = None) -> None:
    """Coordinated strategy ``name`` and its twin blind to the teammates (``name-uncoordinated`` unless
    ``twin``), both of ``entromap.explore.<module>``."""
    _declare(name, module, eq33=eq33)
    _declare(twin or f"{name}-uncoordinated", module, team_aware=False, eq33=eq33)


# Every coordinated strategy S has its twin blind to the teammates, S-uncoordinated (the paper's own
# pair: coordinated, uncoordinated), so a gain can be credited to coordination.
_twins("coordinated", "selection", eq33=True, twin="uncoordinated")
_twins("coordinated-drop", "selection", eq33=True)
_twins("coordinated-occlusion-aware", "selection", eq33=True)
_declare("nearest-frontier", "baselines", team_aware=False)
for _name in ("utility-reduction", "coverage", "information-gain", "information-rate"):
    _twins(_name, "baselines")
del _name
_twins("partitioned", "partition", eq33=True)
_twins("information-rate-assigned", "assignment")
_twins("information-rate-minpos", "minpos")
_twins("information-rate-paths", "routes")
_twins("information-rate-occluded", "baselines")
