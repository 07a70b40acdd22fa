"""The node backend emitting into a Geometry Nodes tree.

Geometry Nodes has the shader trees' Math and Vector Math nodes (same ``bl_idname``, same
operations, float32), so the equation's operations are emitted exactly as for a material;
only the named term groups differ in kind: ``GeometryNodeTree`` groups instanced by
``GeometryNodeGroup`` nodes, built from the same term functions of ``equation.py``. With
``inline=True`` no group is made: every term's nodes go straight into the tree (the
modifier's default: see ``addon/shading_modifier.py`` for the measured difference).
"""

from __future__ import annotations

from .node_backend import NodeBackend


class GeometryNodeBackend(NodeBackend):
    TREE_TYPE = "GeometryNodeTree"
    GROUP_NODE = "GeometryNodeGroup"
    GROUP_SUFFIX = " (Geometry Nodes)"

    def __init__(self, tree, sources=None, full=False, version="", inline=False):
        super().__init__(tree, sources=sources, full=full, version=version)
        self.inline = inline

    def group(self, name, fn, *args):
        if self.inline:
            return fn(self, *args)
        return super().group(name, fn, *args)
