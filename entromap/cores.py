"""Compiled kernels over many independent items, dealt to the machine's cores.

A kernel compiled with ``nogil=True`` runs outside the GIL, so Python threads
run copies of it at once. Each copy takes every ``step``-th item from its
``first`` (neighbouring items cost alike, so the shares come out even) and
writes only those items' outputs: the result is the same for any number of
threads. (numba's own ``prange`` cannot take the ray kernels' tuple arguments,
and its OpenMP layer is not safe to fork, which the sweeps do.)
"""
from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor

CORES = len(os.sched_getaffinity(0))
"""The cores this process may run on."""
_threads = CORES
_pool: ThreadPoolExecutor | None = None


def set_threads(n: int) -> None:
    """Deal kernels to ``n`` threads from now on (1: run them in the calling thread alone), e.g. in
    each worker of a process pool that already fills the cores."""
    global _threads, _pool
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ValueError(f"threads must be an integer >= 1, got {n!r}")
    if _pool is not None and n != _threads:
        _pool.shutdown()
        _pool = None
    _threads = n


def threads() -> int:
    """The threads kernels are dealt to now (:func:`set_threads`)."""
    return _threads


def shared_among(workers: int) -> dict:
    """The ``initializer`` and ``initargs`` of a pool of ``workers`` processes run side by side, each
    dealing kernels to its share of the cores, so that together they fill them once:
    ``ProcessPoolExecutor(workers, **shared_among(workers))``."""
    return {"initializer": set_threads, "initargs": (max(1, CORES // max(1, workers)),)}


def deal(kernel, *args) -> None:
    """Run ``kernel(*args, first, step)`` for first = 0 .. step − 1 on ``step`` threads, and wait."""
    global _pool
    step = _threads
    if step == 1:
        kernel(*args, 0, 1)
        return
    if _pool is None:
        _pool = ThreadPoolExecutor(step - 1, thread_name_prefix="entromap-core")
    others = [_pool.submit(kernel, *args, first, step) for first in range(1, step)]
    kernel(*args, 0, step)
    for job in others:
        job.result()


def _forget_pool() -> None:
    # a forked child has none of its parent's threads: it starts its own pool when it needs one
    global _pool
    _pool = None


os.register_at_fork(after_in_child=_forget_pool)
