"""The refresh's re-entrancy guard: while it is held, a change schedules no refresh (the code
holding it is refreshing, converting or applying a preset, and refreshes itself after).

A module of its own so that the refresh's work (``update.py``) and its handlers (``live.py``)
both use it without importing each other."""

import contextlib

_depth = 0


@contextlib.contextmanager
def suspended():
    """Changes made inside do not trigger a refresh (the caller is refreshing)."""
    global _depth
    _depth += 1
    try:
        yield
    finally:
        _depth -= 1


def held():
    """Whether a ``suspended()`` block is running."""
    return _depth > 0
