"""Render a scene and its float64 reference together, for tests, the demo and the report."""

from __future__ import annotations

import os
import tempfile
import time
from dataclasses import dataclass, replace

import bpy
import numpy as np

from . import gather, gather_mesh, render_setup
from .lighting import reference


@dataclass
class Measured:
    image: np.ndarray  # (H, W, 4) float32 from the EXR
    reference: reference.RenderResult
    seconds: float

    @property
    def covered(self):
        return self.reference.mask & (self.image[..., 3] > 0.999)

    @property
    def interior(self):
        return self.reference.interior() & self.covered


def read_exr(path):
    import OpenEXR

    with OpenEXR.File(str(path)) as f:
        return np.asarray(f.channels()["RGBA"].pixels, dtype=np.float32)


def render_exr(scene, path=None, engine="cycles", resolution=None, samples=1):
    """Render ``scene`` to a float EXR (a temporary file unless ``path``); returns pixels."""
    render_setup.configure(scene, engine, resolution, samples, exr=True)
    own = path is None
    if own:
        fd, path = tempfile.mkstemp(suffix=".exr")
        os.close(fd)
    try:
        render_setup.render_to(scene, path)
        return read_exr(path)
    finally:
        if own and os.path.exists(path):
            os.remove(path)


def reference_of(scene, offset=(0.0, 0.0), full=False):
    """The float64 reference of ``scene`` as it is now; ``offset`` moves the sample point."""
    g = gather.gather(scene)
    cam = g.state.camera
    if offset != (0.0, 0.0):
        left, right, bottom, top = cam.frame
        w, h = cam.resolution
        sx, sy = offset[0] * (right - left) / w, -offset[1] * (top - bottom) / h
        g.state.camera = replace(cam, frame=(left + sx, right + sx, bottom + sy, top + sy))
    meshes = gather_mesh.scene_meshes(scene, bpy.context.evaluated_depsgraph_get())
    return reference.render(g.state, meshes, full=full)


def measure(scene, engine="cycles", resolution=None, samples=1, offset=(0.0, 0.0), path=None):
    start = time.perf_counter()
    image = render_exr(scene, path, engine, resolution, samples)
    seconds = time.perf_counter() - start
    return Measured(image, reference_of(scene, offset), seconds)
