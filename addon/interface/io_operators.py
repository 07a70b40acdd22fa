"""File > Export > OpenGL Lighting and File > Import > OpenGL Lighting; File > Export > glTF
with Classic Lighting."""

import os

import bpy
from bpy.props import BoolProperty, CollectionProperty, EnumProperty, StringProperty

from bpy_extras.io_utils import ExportHelper, ImportHelper

from ..files import gl_io, gl_program_io, gltf_export
from ..lighting.state import StateError


def _follow_extension(op, context, ext, known):
    """ExportHelper's check, the file's extension following the chosen format (``known``:
    the extensions of the other formats, replaced)."""
    op.filename_ext = ext
    root, old = os.path.splitext(op.filepath)
    if old.lower() in known and old.lower() != ext:
        op.filepath = root + ext
        return True
    return ExportHelper.check(op, context)


class EXPORT_SCENE_OT_classic_gl_lighting(bpy.types.Operator, ExportHelper):
    """Export the scene's classic lighting as OpenGL fixed-function state (JSON, C or GLSL),
    as a GLSL program (vertex and fragment shaders) or as a WebGL2 page that draws it"""

    bl_idname = "export_scene.classic_gl_lighting"
    bl_label = "Export OpenGL Lighting"
    bl_options = {"PRESET"}

    filename_ext = ".json"
    filter_glob: StringProperty(default="*.json;*.c;*.glsl;*.vert;*.html", options={"HIDDEN"})
    # Blender's identifiers are upper case; the export takes the file format's lower-case
    # names (form "json", frame "world", axes "gl"), as scripts/export_gl.py's options do.
    form: EnumProperty(name="Form", default="JSON", items=[
        ("JSON", "JSON", "The reference form (classic-shading.gl-lighting, version 1, or 2 "
                         "with textures, colour material, fog or light links)", 0),
        ("C", "C", "A compilable C function of glLight/glMaterial/glLightModel calls", 1),
        ("GLSL", "GLSL", "GLSL constants of the same numbers and an emulation function", 2),
        ("GLSL_PROGRAM", "GLSL Program", "A vertex and a fragment shader that draw the scene "
                                         "as fixed-function OpenGL would (FILE.vert, FILE.frag, "
                                         "and the state as FILE.json beside them)", 3),
        ("HTML", "HTML Page", "One self-contained page that draws the scene in WebGL2 with the "
                              "program, a mode switch and an orbiting camera", 4)])
    glsl: EnumProperty(name="GLSL", default="120", items=[
        ("120", "1.20", "GLSL 1.20 (OpenGL 2.1 and later)", 0),
        ("300es", "ES 3.00", "GLSL ES 3.00 (WebGL2, OpenGL ES 3.0); the page always uses it", 1)])
    frame: EnumProperty(name="Frame", default="WORLD", items=[
        ("WORLD", "World", "Positions in world space; load the view matrix before them", 0),
        ("EYE", "Eye", "Positions in eye (camera) space; load the identity before them", 1)])
    axes: EnumProperty(name="Axes", default="BLENDER", items=[
        ("BLENDER", "Blender (Z up)", "Keep Blender's axes", 0),
        ("GL", "OpenGL (Y up)", "Convert to Y up: (x, y, z) -> (x, z, -y)", 1)])
    keep_strongest: BoolProperty(
        name="Keep 8 Strongest", default=False,
        description="C form, program and page: with more than 8 lights (GL_MAX_LIGHTS is at "
                    "least 8: GL_LIGHT0..GL_LIGHT7), keep the 8 strongest by summed RGB "
                    "(default off: refuse)")

    def form_name(self):
        """The export's name of the form (the file format's: "json", "glsl-program")."""
        return self.form.lower().replace("_", "-")

    def check(self, context):
        return _follow_extension(self, context, gl_program_io.ALL_EXTENSIONS[self.form_name()],
                                 gl_program_io.ALL_EXTENSIONS.values())

    def execute(self, context):
        try:
            form = self.form_name()
            doc = gl_program_io.export_file(context.scene, self.filepath, form=form,
                                    frame=self.frame.lower(), axes=self.axes.lower(),
                                    keep_strongest=self.keep_strongest,
                                    view_layer=context.view_layer,
                                    glsl=self.glsl if form == "glsl-program" else None)
        except (StateError, OSError) as exc:
            self.report({"ERROR"}, f"Nothing written: {exc}")
            return {"CANCELLED"}
        for w in doc["warnings"]:
            self.report({"WARNING"}, w)
        textures = sum(1 for m in doc["materials"] if m.get("texture"))
        self.report({"INFO"}, f"Exported {len(doc['lights'])} light(s), "
                              f"{len(doc['materials'])} material(s)"
                              + (f", {textures} texture(s) as PNG beside it" if textures else "")
                              + f" to {self.filepath}")
        return {"FINISHED"}


class IMPORT_SCENE_OT_classic_gl_lighting(bpy.types.Operator, ImportHelper):
    """Import OpenGL lighting state (version-1 or version-2 JSON): create or update lights,
    the classic settings of materials with the same names (textures from the PNGs beside
    the file, colour material), the fog and light links. Also what a .json dropped on the 3D
    viewport runs"""

    bl_idname = "import_scene.classic_gl_lighting"
    bl_label = "Import OpenGL Lighting"
    bl_options = {"REGISTER", "UNDO"}

    filename_ext = ".json"
    filter_glob: StringProperty(default="*.json", options={"HIDDEN"})
    # what Blender's file browser and a drag and drop (FileHandler) fill in, as for the
    # bundled importers: the folder and the names in it
    directory: StringProperty(subtype="DIR_PATH", options={"SKIP_SAVE", "HIDDEN"})
    files: CollectionProperty(type=bpy.types.OperatorFileListElement,
                              options={"SKIP_SAVE", "HIDDEN"})
    replace_lights: BoolProperty(
        name="Replace Lights", default=False,
        description="Remove the scene's lights that the file does not name (default off: "
                    "lights the file does not name are kept, as extra GL_LIGHTi)")

    def paths(self):
        """The files to import: each of ``files`` in ``directory``, else ``filepath``."""
        names = [f.name for f in self.files if f.name]
        if self.directory and names:
            return [os.path.join(self.directory, n) for n in names]
        return [self.filepath] if self.filepath else []

    def invoke(self, context, event):
        """A drop (the path is set): confirm in a popup; the menu: the file browser."""
        return self.invoke_popup(context)

    def execute(self, context):
        paths = self.paths()
        if not paths:
            self.report({"ERROR"}, "Nothing changed: no file given")
            return {"CANCELLED"}
        path, done, warnings = paths[0], 0, []
        try:
            for path in paths:  # every file checked whole before any is applied
                gl_io.read_file(path)
            for path in paths:
                warnings += gl_io.import_file(context.scene, path, self.replace_lights)
                done += 1
        except StateError as exc:
            what = f"stopped after {done} file(s)" if done else "Nothing changed"
            self.report({"ERROR"}, f"{what}: {os.path.basename(path)}: {exc}")
            return {"CANCELLED"}
        for w in warnings:
            self.report({"WARNING"}, w)
        self.report({"INFO"}, f"Imported {', '.join(paths)}")
        return {"FINISHED"}


class EXPORT_SCENE_OT_classic_gltf(bpy.types.Operator, ExportHelper):
    """Export the classic meshes with their lit colours as COLOR_0, unlit materials and the
    lights as KHR_lights_punctual, through Blender's own glTF exporter"""

    bl_idname = "export_scene.classic_gltf"
    bl_label = "Export glTF with Classic Lighting"
    bl_options = {"PRESET"}

    filename_ext = ".glb"
    filter_glob: StringProperty(default="*.glb;*.gltf", options={"HIDDEN"})
    file_format: EnumProperty(name="Format", default="GLB", items=[
        ("GLB", "glTF Binary (.glb)", "One file", 0),
        ("GLTF", "glTF Separate (.gltf + .bin)", "The JSON, its buffer and images beside it",
         1)])
    mode: EnumProperty(name="Mode", default="MATERIALS", items=[
        ("MATERIALS", "As the Materials", "Gouraud and flat as each material is; per-pixel "
                                          "lit per vertex (Gouraud)", 0),
        ("GOURAUD", "Gouraud", "Every classic material lit per vertex", 1),
        ("FLAT", "Flat", "Every classic material lit per polygon (split vertices)", 2)])
    colors: EnumProperty(name="Colours", default="OPENGL", items=[
        ("OPENGL", "OpenGL Values", "COLOR_0 holds what the OpenGL framebuffer holds: for "
                                    "an engine showing vertex colours as they are (three.js "
                                    "with colour management off, linear output)", 0),
        ("LINEAR", "Linear", "COLOR_0 sRGB-decoded, for colour-managed engines: the "
                             "vertices show the same, insides of triangles a little "
                             "lighter (interpolated in linear light)", 1)])

    def check(self, context):
        return _follow_extension(self, context,
                                 ".glb" if self.file_format == "GLB" else ".gltf",
                                 (".glb", ".gltf"))

    def execute(self, context):
        try:
            report = gltf_export.export_gltf(
                context.scene, self.filepath, view_layer=context.view_layer,
                mode=None if self.mode == "MATERIALS" else self.mode,
                linear=self.colors == "LINEAR")
        except (StateError, OSError, RuntimeError) as exc:
            self.report({"ERROR"}, f"Nothing written: {exc}")
            return {"CANCELLED"}
        for w in report.warnings:
            self.report({"WARNING"}, w)
        self.report({"INFO"}, f"Exported {len(report.objects)} object(s), "
                              f"{len(report.lights)} light(s) to {self.filepath}")
        return {"FINISHED"}


class CLASSIC_SHADING_FH_gl_lighting(bpy.types.FileHandler):
    """Drag and drop: a lighting .json dropped on the 3D viewport runs the importer (with
    the same checks as File > Import > OpenGL Lighting)."""

    bl_idname = "CLASSIC_SHADING_FH_gl_lighting"
    bl_label = "OpenGL Lighting"
    bl_import_operator = IMPORT_SCENE_OT_classic_gl_lighting.bl_idname
    bl_file_extensions = ".json"

    @classmethod
    def poll_drop(cls, context):
        area = getattr(context, "area", None)
        return area is not None and area.type == "VIEW_3D"


def _export_menu(self, context):
    self.layout.operator(EXPORT_SCENE_OT_classic_gl_lighting.bl_idname,
                         text="OpenGL Lighting (.json, .c, .glsl, .vert, .html)")


def _gltf_menu(self, context):
    self.layout.operator(EXPORT_SCENE_OT_classic_gltf.bl_idname,
                         text="glTF with Classic Lighting (.glb, .gltf)")


def _import_menu(self, context):
    self.layout.operator(IMPORT_SCENE_OT_classic_gl_lighting.bl_idname,
                         text="OpenGL Lighting (.json)")


classes = (EXPORT_SCENE_OT_classic_gl_lighting, IMPORT_SCENE_OT_classic_gl_lighting,
           EXPORT_SCENE_OT_classic_gltf, CLASSIC_SHADING_FH_gl_lighting)


def register():  # after the classes (addon/__init__.py registers them)
    bpy.types.TOPBAR_MT_file_export.append(_export_menu)
    bpy.types.TOPBAR_MT_file_export.append(_gltf_menu)
    bpy.types.TOPBAR_MT_file_import.append(_import_menu)


def unregister():
    bpy.types.TOPBAR_MT_file_import.remove(_import_menu)
    bpy.types.TOPBAR_MT_file_export.remove(_gltf_menu)
    bpy.types.TOPBAR_MT_file_export.remove(_export_menu)
