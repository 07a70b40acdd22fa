"""The pure core of Classic Shading: state, equation, numpy backend, reference renderer.

numpy only, never bpy: tests, exporters and command-line tools use it without Blender.
"""
