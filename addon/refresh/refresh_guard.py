"""What the refresh's work (``update.py``) and its handlers (``live.py``) share, in a module of
its own so that neither imports the other: the re-entrancy guard (while it is held, a change
schedules no refresh: the code holding it is refreshing, converting or applying a preset, and
refreshes itself after) and, per scene, whether its last refresh left an object to the numpy
bake (the one thing a move of a light, the camera or an object can make stale)."""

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


_baked = {}  # (scene pointer, name) -> whether its last refresh left an object to the numpy bake


def _scene_id(scene):
    return (scene.as_pointer(), scene.name)


def record_baked(scene, baked):
    """After a refresh of ``scene``: whether it left an object to the numpy bake; None: unknown
    (the refresh is running or failed)."""
    if baked is None:
        _baked.pop(_scene_id(scene), None)
    else:
        _baked[_scene_id(scene)] = bool(baked)


def forget_baked():
    """Something changed that may leave objects to the numpy bake, or take them from it: the
    next move refreshes (and the refresh records again)."""
    _baked.clear()


def may_be_baked(scenes) -> bool:
    """Whether any of ``scenes`` has, or may have (nothing recorded), a numpy-baked object."""
    return any(_baked.get(_scene_id(s), True) for s in scenes)
