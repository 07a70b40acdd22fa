"""Render a scene and its float64 reference together, for tests, the demo and the report.

Harness, not extension: it reads EXRs with OpenEXR (which Blender does not ship), so it lives
beside the scripts and is never in the zip. Import it after ``classic_loader.load()``."""

from __future__ import annotations

import os
import tempfile
import time
from dataclasses import dataclass, replace

import bpy

import numpy as np

from classic_shading.addon.lighting import reference
from classic_shading.addon.scene import gather, gather_mesh

from . import render_setup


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

    @property
    def off_edges(self):
        """Covered pixels not on a triangle edge (nor on a silhouette)."""
        return self.reference.triangle_interior() & self.covered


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


def reference_of(scene, offset=(0.0, 0.0), full=False, interpolation="perspective", mode=None):
    """The float64 reference of ``scene`` as it is now; ``offset`` moves the sample point."""
    state, meshes = traced(scene, offset)
    return reference.render(state, meshes, full=full, interpolation=interpolation, mode=mode)


def traced(scene, offset=(0.0, 0.0), materials=None):
    """What the reference of ``scene`` traces: its state (the camera's frame moved by
    ``offset`` px; ``materials``: its classic materials, default the rendered objects') and
    its meshes."""
    bpy.context.view_layer.update()  # objects linked since the last evaluation take part
    g = gather.gather(scene, materials=materials)
    for material in g.state.materials:  # the reference samples the texels OpenGL would
        if material.texture is not None:
            material.texture.texels = gather.texels_of(bpy.data.images[material.texture.image])
    cam = g.state.camera
    if offset != (0.0, 0.0):
        left, right, bottom, top = cam.frame
        w, h = cam.resolution
        sx, sy = offset[0] * (right - left) / w, -offset[1] * (top - bottom) / h
        g.state.camera = replace(cam, frame=(left + sx, right + sx, bottom + sy, top + sy))
    meshes = gather_mesh.scene_meshes(scene, bpy.context.evaluated_depsgraph_get())
    return g.state, meshes


_offsets = {}


def cycles_sample_offset():
    """Where Cycles (1 sample, Box filter 0.01) samples a pixel, from its centre, in pixels
    (x right, y down): read off a calibration render whose emission is the hit position.

    Measured (+1/2048, -1/2048) on 4.2 and 5.3, the same for every seed and pattern: the
    quantization of Cycles' filter table, not noise."""
    if "cycles" in _offsets:
        return _offsets["cycles"]
    scene = bpy.data.scenes.new("Classic Calibration")
    try:
        size, width = 4.0, 8
        cam = bpy.data.objects.new("Classic Calibration Camera", bpy.data.cameras.new("cal"))
        cam.data.type, cam.data.ortho_scale = "ORTHO", size
        cam.location = (0.0, 0.0, 5.0)
        scene.collection.objects.link(cam)
        scene.camera = cam
        mesh = bpy.data.meshes.new("cal")
        mesh.from_pydata([(-9, -9, 0), (9, -9, 0), (9, 9, 0), (-9, 9, 0)], [], [(0, 1, 2, 3)])
        plane = bpy.data.objects.new("Classic Calibration Plane", mesh)
        scene.collection.objects.link(plane)
        mat = bpy.data.materials.new("Classic Calibration")
        if bpy.app.version < (5, 0, 0):
            mat.use_nodes = True
        nodes, links = mat.node_tree.nodes, mat.node_tree.links
        nodes.clear()
        geo = nodes.new("ShaderNodeNewGeometry")
        emit = nodes.new("ShaderNodeEmission")
        out = nodes.new("ShaderNodeOutputMaterial")
        links.new(geo.outputs["Position"], emit.inputs["Color"])
        links.new(emit.outputs["Emission"], out.inputs["Surface"])
        mesh.materials.append(mat)
        image = render_exr(scene, engine="cycles", resolution=(width, width))
        x = (image[..., 0].astype(np.float64) + size / 2) / size * width
        y = (size / 2 - image[..., 1].astype(np.float64)) / size * width
        centres = np.arange(width) + 0.5
        dx = float(np.median(x - centres[None, :]))
        dy = float(np.median(y - centres[:, None]))
        _offsets["cycles"] = (dx, dy)
    finally:
        for obj in list(scene.objects):
            bpy.data.objects.remove(obj)
        bpy.data.scenes.remove(scene)
    return _offsets["cycles"]


def measure(scene, engine="cycles", resolution=None, samples=1, offset=(0.0, 0.0), path=None):
    start = time.perf_counter()
    image = render_exr(scene, path, engine, resolution, samples)
    seconds = time.perf_counter() - start
    return Measured(image, reference_of(scene, offset), seconds)
