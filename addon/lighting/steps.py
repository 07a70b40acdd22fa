"""Long computations as generators: a modal operator runs them a step at a time, a script to
the end (no bpy).

A stepped computation is a generator that yields ``Progress`` after each step of work and
returns its result; ``run`` drives one to its end. A modal operator calls ``next`` on it once
per timer event, so that Blender redraws and reads Esc between steps, and cancels by
``close``: nothing it computed has been written anywhere by then. ``rounds`` spreads a
step's pieces of work over threads (numpy lets go of the GIL in its loops).
"""

from __future__ import annotations

import concurrent.futures
import os
from dataclasses import dataclass


@dataclass(frozen=True)
class Progress:
    """``done`` of ``total`` items of ``stage`` (a few words saying what is computed)."""

    stage: str
    done: int
    total: int


def run(steps):
    """Drive a stepped computation to its end and return its result."""
    while True:
        try:
            next(steps)
        except StopIteration as stop:
            return stop.value


def relabel(steps, stage: str, base: int, total: int):
    """A stepped computation's progress as part of a larger one: ``base`` items already done
    of ``total``, under ``stage``. Returns its result (``yield from``)."""
    while True:
        try:
            p = next(steps)
        except StopIteration as stop:
            return stop.value
        yield Progress(stage, base + p.done, total)


def workers(threads=None) -> int:
    """Threads for ``rounds``: ``threads``, else the cores that other work leaves idle (the
    1-minute load average taken off the machine's cores), at least 1, at most 4. Threads on
    busy cores cost more than they give: numpy's loops let go of the GIL, but the Python
    between them passes it from thread to thread only while both have a core (measured on a
    2-core machine at load 3.9, the bunny's search: 13.5-16.1 s on 1 thread, 19.0-19.6 s on
    2, and 17-20 % more CPU)."""
    if threads:
        return threads
    cores = os.cpu_count() or 1
    try:
        busy = int(round(os.getloadavg()[0]))
    except (AttributeError, OSError):  # no load average (Windows): assume none
        busy = 0
    return max(1, min(cores - busy, 4))


def rounds(fn, items, threads=None):
    """``fn`` over ``items`` (a list), ``threads`` at a time: yields each round's results, in
    order. One thread (or one item) runs them here, with no pool."""
    n = workers(threads)
    if n <= 1 or len(items) <= 1:
        for item in items:
            yield [fn(item)]
        return
    with concurrent.futures.ThreadPoolExecutor(n) as pool:
        for start in range(0, len(items), n):
            yield list(pool.map(fn, items[start:start + n]))
