"""Where a selection's time goes: wall time per term, for the benchmark and a viewpoint's planning time."""
from __future__ import annotations

import time
from functools import wraps


class Profiler:
    """Seconds spent in each timed call, less those of timed calls made inside it."""

    def __init__(self):
        self.timings: dict[str, float] = {}
        self._nested: list[float] = []

    def seconds(self, name: str) -> float:
        """Seconds spent so far in calls named ``name`` (0 before the first)."""
        return self.timings.get(name, 0.0)


def timed(fn):
    """Add each call's own wall time to ``self.profiler`` under the function's name."""
    @wraps(fn)
    def wrapper(self, *args, **kwargs):
        profiler = self.profiler
        profiler._nested.append(0.0)
        t0 = time.perf_counter()
        try:
            return fn(self, *args, **kwargs)
        finally:
            elapsed = time.perf_counter() - t0
            inner = profiler._nested.pop()
            profiler.timings[fn.__name__] = profiler.timings.get(fn.__name__, 0.0) + elapsed - inner
            if profiler._nested:
                profiler._nested[-1] += elapsed
    return wrapper
