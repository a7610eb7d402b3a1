"""The mission command's progress: named phases, then a bar towards the mission's stop, with an ETA.

A mission stops at the entropy fraction ``stop_entropy_fraction`` or at the time limit, whichever
comes first, so the bar shows the nearer of the two: how far H/H0 went from 1 towards the stop
fraction, or simulated time towards the limit. On a terminal it is a rich live display on standard
error; elsewhere (a log, a pipe) a line per phase and per tenth of the way, so logs stay short.
"""
from __future__ import annotations

import bisect
import math
import sys
import time

LOADING = "loading the world"
COMPILING = "compiling kernels, first run only"
"""The first cycle: numba compiles the kernels on the first run after an install, then reads them
from its cache (a first cycle then takes a fraction of a second)."""
MISSION = "mission"
WRITING = "writing the outputs"
STEPS = 1000
"""The bar's resolution."""
MIN_ELAPSED_S = 3.0
"""No ETA before the mission has run this long: its thirds would be a cycle or two."""
MAX_GROWTH = 20.0
"""No ETA beyond e^20 times the elapsed time (a mission that has all but stalled)."""


def completion(time_s: float, fraction: float, stop_fraction: float, max_time_s: float) -> tuple[float, str]:
    """How far the mission is towards its stop, in [0, 1], and which stop is the nearer:
    ``"entropy"`` (H/H0 from 1 towards ``stop_fraction``) or ``"time"`` (towards ``max_time_s``)."""
    by_entropy = (1.0 - fraction) / (1.0 - stop_fraction)
    by_time = time_s / max_time_s
    nearer = max(by_entropy, by_time)
    return min(max(nearer, 0.0), 1.0), "entropy" if by_entropy >= by_time else "time"


def eta_s(samples) -> float | None:
    """Wall seconds left, from ``(wall s, completion)`` samples in time order, by a decline curve [1]_.

    The completion gained over each of the last two thirds of the elapsed time, D1 then D2, says how
    the pace slows: by k = D2 / D1 a third. A pace falling by k every third (an exponential decline,
    of which a steady pace, k = 1, is the case that does not slow) reaches the stop after n more
    thirds, D2 (k + k² + ... + kⁿ) = 1 − done. The entropy falls ever more slowly, often more slowly
    than that (the last voxels are the hardest to see): when that sum never reaches the stop, the pace
    is taken to fall as 1 / elapsed time (the harmonic decline), gaining D2 each time the elapsed time
    grows by half. None while the mission has run less than :data:`MIN_ELAPSED_S`, gained nothing
    over either third, or would need more than e^:data:`MAX_GROWTH` times its elapsed time.

    References
    ----------
    .. [1] J. J. Arps, "Analysis of decline curves", Trans. AIME 160(1), 1945, pp. 228-247.
    """
    if len(samples) < 2:
        return None
    (start, _), (now, done) = samples[0], samples[-1]
    third = (now - start) / 3
    if third < MIN_ELAPSED_S / 3:
        return None
    d1 = _completion_at(samples, start + 2 * third) - _completion_at(samples, start + third)
    d2 = done - _completion_at(samples, start + 2 * third)
    if d1 <= 0 or d2 <= 0:
        return None
    left, k = 1.0 - done, d2 / d1
    if k >= 1:                                 # not slowing: the last third's pace
        return left / d2 * third
    if left < d2 * k / (1 - k):                # the geometric sum reaches the stop
        return third * math.log(1 - left * (1 - k) / (d2 * k)) / math.log(k)
    growth = left / d2 * math.log(1.5)          # e^growth: how much longer the mission has run by then
    return 3 * third * math.expm1(growth) if growth < MAX_GROWTH else None


def _completion_at(samples, wall: float) -> float:
    """The completion at wall time ``wall``, interpolated between the samples around it."""
    i = bisect.bisect_left(samples, (wall,))
    if i == 0:
        return samples[0][1]
    (w0, d0), (w1, d1) = samples[i - 1], samples[min(i, len(samples) - 1)]
    return d1 if w1 <= w0 else d0 + (d1 - d0) * (wall - w0) / (w1 - w0)


def _clock(seconds: float | None) -> str:
    if seconds is None:
        return "ETA  -:--"
    return f"ETA {int(seconds // 60):2d}:{int(seconds % 60):02d}"


class MissionProgress:
    """Context manager and the runner's ``progress(time_s, entropy_fraction)`` callback; ``on_loaded``
    is the runner's world-loaded callback. Nothing of it feeds back into the mission."""

    def __init__(self, quiet: bool = False, stream=None):
        self.stop_fraction = 0.5
        self.max_time_s = 3600.0
        self.stream = stream or sys.stderr
        self.quiet = quiet
        self.live = None
        self.task = None
        self.phase = None
        self.next_line = 0.1
        self.samples = []
        self.t0 = time.perf_counter()

    def __enter__(self):
        if not self.quiet and self.stream.isatty():
            from rich.console import Console
            from rich.progress import BarColumn, Progress, SpinnerColumn, TaskProgressColumn, TextColumn

            self.live = Progress(SpinnerColumn(), TextColumn("{task.description}"), BarColumn(bar_width=24),
                                 TaskProgressColumn(), TextColumn("{task.fields[eta]}"),
                                 TextColumn("{task.fields[status]}"), console=Console(file=self.stream),
                                 transient=True)
            self.live.__enter__()
            self.task = self.live.add_task(LOADING, total=None, status="", eta="")
        self._enter_phase(LOADING)
        return self

    def aim(self, stop_fraction: float, max_time_s: float) -> None:
        """The mission's two stops, once its configuration is read."""
        self.stop_fraction, self.max_time_s = stop_fraction, max_time_s

    def on_loaded(self, time_s: float) -> None:
        """The world is loaded and the robots stand at their starts (at ``time_s``, when resumed)."""
        self._enter_phase(COMPILING)

    def __call__(self, time_s: float, fraction: float) -> None:
        if self.phase != MISSION:
            self._enter_phase(MISSION)
            if self.live:
                self.live.reset(self.task, total=STEPS, description=MISSION)
        done, nearer = completion(time_s, fraction, self.stop_fraction, self.max_time_s)
        self.samples.append((time.perf_counter(), done))      # the pace counts from the first cycle's end
        status = (f"H/H0 {fraction:.3f} → {self.stop_fraction:g}  t {time_s:5.0f} s" if nearer == "entropy" else
                  f"t {time_s:5.0f} → {self.max_time_s:g} s  H/H0 {fraction:.3f}")
        eta = _clock(eta_s(self.samples)) if done < 1 else ""
        if self.live:
            self.live.update(self.task, completed=round(STEPS * done), status=status, eta=eta)
        elif not self.quiet and done >= self.next_line:
            self._line(f"{100 * done:3.0f}%  {status}  {eta}".rstrip())
            while self.next_line <= done:
                self.next_line += 0.1

    def writing(self) -> None:
        """The mission has stopped; its outputs are being written."""
        self._enter_phase(WRITING)
        if self.live:
            self.live.update(self.task, status="", eta="")      # the bar stays as the mission left it

    def __exit__(self, *exc):
        if self.live:
            self.live.__exit__(*exc)

    def _enter_phase(self, name: str) -> None:
        self.phase = name
        if self.live:
            self.live.update(self.task, description=name)
        elif not self.quiet and name != MISSION:          # the mission's own lines follow
            self._line(f"{name} ...")

    def _line(self, text: str) -> None:
        print(f"[{time.perf_counter() - self.t0:6.1f} s] {text}", file=self.stream, flush=True)


def closing_lines(out_dir, record_name: str | None = None) -> list[str]:
    """What the mission left and what to do with it, for a reader who has not read the docs."""
    d = str(out_dir)
    lines = [f"outputs in {d}/:",
             "  report.html   the summary, the pictures and the 3-D map in one page: open it in a browser",
             "  map.ply       the map as coloured cubes, for MeshLab, CloudCompare or Open3D (map.wrl: VRML)",
             "  mission.png, entropy.png, summary.json, entropy.csv, config.toml, map.npz (the native map)"]
    nxt = [f"entromap info {d}/map.npz", f"entromap export {d}/map.npz {d}/map.bt  (OctoMap, for octovis)"]
    if record_name:
        nxt.insert(0, f"entromap view {d}  (the rerun recording {record_name})")
    lines.append("next:  " + "\n       ".join(nxt))
    lines.append(f"again: entromap mission --config {d}/config.toml")
    return lines
