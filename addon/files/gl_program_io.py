"""Exporting the program form (``glsl-program``: STEM.vert, STEM.frag and STEM.json) and the
page that shows it (``html``: one self-contained STEM.html): Blender's side of them, and the
export's front door for every form (``export_file``).

Both are made from the scene's gathered state through ``lighting.glsl_program`` (the one
equation, emitted as GLSL) in the world frame; the JSON written beside the shaders is the
same state's document (its camera's view and projection matrices, the order of the materials
that ``classic_material`` indexes and of the lights that ``classic_light_enabled`` switches,
the textures as PNGs beside it, the objects' lights and the blending), so that a program
finds there everything the shaders do not hold. Written whole or not at all.
"""

from __future__ import annotations

import os

import bpy

from ..lighting import gl_export, gl_writers, glsl_program, html_page, png_codes
from ..lighting.state import StateError
from ..scene import gather as gather_mod
from . import draw_lists, gl_io

FORMS = ("glsl-program", "html")
EXTENSIONS = {"glsl-program": ".vert", "html": ".html"}
ALL_FORMS = gl_io.FORMS + FORMS  # what the export operator and export_gl.py offer
ALL_EXTENSIONS = {**gl_io.EXTENSIONS, **EXTENSIONS}
ENDINGS = (".vert", ".frag", ".json", ".html")  # what a given path's root is found under


def root_of(path: str) -> str:
    """``path`` without the ending the form's files take (STEM.vert -> STEM)."""
    root, ext = os.path.splitext(path)
    return root if ext.lower() in ENDINGS else path


def export_program(scene, glsl="120", axes="blender", keep_strongest=False, view_layer=None,
                   stem=""):
    """(program, document, textures) of the scene: the ``glsl_program.Program`` in GLSL
    ``glsl``, the world-frame document in ``axes`` and its textures' codes (PNG path ->
    codes); raises StateError on bad values (more lights than the program holds too)."""
    view_layer = view_layer or (bpy.context.view_layer if bpy.context.scene == scene
                                else scene.view_layers[0])
    view_layer.update()
    g = gather_mod.gather(scene, view_layer)
    images = gl_io._image_files(g.state, stem)
    warnings = list(g.warnings)
    textures = gl_io._texture_codes(g.state, images, warnings)
    doc = gl_export.document(g.state, "world", axes, gl_io.generator(), g.excluded, warnings,
                             images)
    if len(doc["lights"]) > glsl_program.MAX_LIGHTS and keep_strongest:
        doc = gl_export.strongest(doc, glsl_program.MAX_LIGHTS)
    program = glsl_program.program(glsl_program.in_axes(g.state, axes), glsl,
                                   lights=[e["name"] for e in doc["lights"]])
    return program, doc, textures


def export_file(scene, path, form="json", glsl=None, **options):
    """Write the scene's lighting to ``path`` in any form: JSON, C and GLSL by
    ``gl_io.export_file``, the program form and the page here. Returns the document."""
    if form in FORMS:
        return export_files(scene, path, form, glsl=glsl, **options)
    if glsl is not None:
        raise StateError("export", "glsl", form, "has no shading language version: --glsl "
                         "is for glsl-program")
    return gl_io.export_file(scene, path, form=form, **options)


def export_files(scene, path, form="glsl-program", frame="world", axes="blender",
                 keep_strongest=False, view_layer=None, glsl=None):
    """Write the form's files for ``path`` (its root: STEM.vert, STEM.frag, STEM.json and
    the PNGs; or STEM.html), whole or not at all; returns the document."""
    if form not in FORMS:
        raise StateError("export", "form", form, f"is not one of {', '.join(FORMS)}")
    if frame != "world":
        raise StateError("export", "frame", frame,
                         "is not available for the program form: it lights in world space "
                         "with the view matrix a uniform (export in the world frame)")
    if form == "html":
        if glsl not in (None, "300es"):
            raise StateError("export", "glsl", glsl, "is not what the page runs: WebGL2 "
                             "takes GLSL ES 3.00 (300es)")
        glsl = "300es"
    root = root_of(path)
    stem = os.path.basename(root)
    program, doc, textures = export_program(scene, glsl or "120", axes, keep_strongest,
                                            view_layer, stem)
    folder = os.path.dirname(os.path.abspath(root))
    if form == "html":
        if doc["camera"] is None:
            raise StateError("export", "camera", None, "is missing: the page draws from the "
                             "scene camera (add one)")
        meshes = draw_lists.mesh_draws(scene, doc)
        gl_io.write_atomically(root + ".html", html_page.page(program, doc, meshes, textures))
        return doc
    files = {os.path.join(folder, rel): png_codes.encode(codes)
             for rel, codes in textures.items()}
    files[root + ".vert"] = program.vertex.encode("utf-8")
    files[root + ".frag"] = program.fragment.encode("utf-8")
    gl_io.write_atomically(root + ".json", gl_writers.to_json(doc), files)
    return doc
