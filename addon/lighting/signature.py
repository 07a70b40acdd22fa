"""A fingerprint of everything in a state that is a constant of the generated trees.

Positions, directions and the spot cone reach the trees live (drivers), so they are left
out: moving a light never regenerates anything. Any other change gives a new fingerprint.
"""

from __future__ import annotations

import hashlib
from dataclasses import asdict

LIVE_LIGHT_KEYS = ("position", "direction", "spot_direction", "spot_cutoff")


def structure_key(state, extra="") -> str:
    lights = []
    for light in state.lights:
        d = asdict(light)
        for key in LIVE_LIGHT_KEYS:
            d.pop(key, None)
        lights.append(sorted(d.items()))
    parts = [
        extra,
        repr(lights),
        repr([sorted(asdict(m).items()) for m in state.materials]),
        repr(sorted(asdict(state.light_model).items())),
        repr(state.camera.name if state.camera else None),
        repr(state.fog),  # version 2: fog and which lights reach which object
        repr(state.objects),
        repr(_fog_pruned(state)),  # LINEAR fog that starts beyond the far plane: left out
    ]
    return hashlib.sha1("\n".join(parts).encode()).hexdigest()


def _fog_pruned(state) -> bool:
    from .equation import scene_fog

    return state.fog is not None and scene_fog(state) is None
