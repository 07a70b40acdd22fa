"""The pure core of Classic Shading: every fact that needs no Blender. The state and its
validation, the equation, its numpy backends, the float64 reference renderer (with the one
shade-and-finish of a material), the conversions of Blender's values, the preset tables, the
trees' keys, and the lighting file format (export, writers, import, PNG codes).

numpy only, never bpy: tests, exporters and command-line tools use it without Blender.
"""
