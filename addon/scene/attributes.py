"""The mesh attributes the extension stores, by name, and which of them a material needs.

The numpy bake (``refresh/bake.py``) writes them, the shader trees and the Geometry Nodes
modifier read or write the same names: they are here, below all three, so that each reads
them from the scene's room rather than from the room above it.
"""

from __future__ import annotations

GOURAUD = "classic_shading_gouraud"
GOURAUD_SPECULAR = "classic_shading_gouraud_specular"
GOURAUD_BACK = "classic_shading_gouraud_back"
GOURAUD_BACK_SPECULAR = "classic_shading_gouraud_back_specular"
FACE_POINT = "classic_shading_face_point"
FACE_NORMAL = "classic_shading_face_normal"
FACE_COLOR = "classic_shading_face_color"  # flat colour material: the face's colour
# version 3: the vertex colour's alpha where it is the lit alpha of a material whose alpha
# matters (colour material of DIFFUSE, with an alpha test or blending)
GOURAUD_ALPHA = "classic_shading_gouraud_alpha"  # per vertex or corner, clamped to [0, 1]
FACE_ALPHA = "classic_shading_face_alpha"  # the polygon's, by its flat rule
NORMAL = "classic_shading_normal"
OWN = "classic_shading_attributes"  # mesh ID property: names of the attributes we made
MODIFIER = "Classic Shading"  # the modifier's name (modifier/shading_modifier.py's)


def needs_bake(material) -> bool:
    """Whether the objects of ``material`` need attributes (every classic mode does: Gouraud
    its colours, flat its lighting points, per-pixel the normals it interpolates)."""
    return bool(material.classic_shading.use)


def pixel_normals(material):
    """The normals a per-pixel lighting of ``material`` interpolates from ``NORMAL`` (its
    vertex-normal method), or None: per-pixel itself, and a Gouraud one showing its error
    heatmap (whose per-pixel half is on Blender's normals, heatmap_tree.py)."""
    cs = material.classic_shading
    if not cs.use:
        return None
    if cs.mode == "PIXEL":
        return cs.vertex_normals
    if cs.mode == "GOURAUD" and cs.show_gouraud_error:
        return "BLENDER"
    return None


def reads_corner_normals(material) -> bool:
    """Whether ``material`` is lit with Blender's own corner normals (split and custom):
    Gouraud and per-pixel on Blender's normals, flat at the provoking vertex."""
    cs = material.classic_shading
    return cs.use and cs.vertex_normals == "BLENDER" and (
        cs.mode != "FLAT" or cs.flat_rule == "PROVOKING")


def transform_free(material) -> bool:
    """Whether what ``material``'s objects store is in object space and lit by the tree (flat,
    per-pixel), so it depends on neither the object's move nor the lights: only Gouraud is
    lit where it is stored (per-pixel's normals' lengths follow its scale alone)."""
    return material.classic_shading.mode != "GOURAUD"


def needs_vertex_alpha(material) -> bool:
    """Whether the Gouraud or flat lighting of ``material`` (a Blender material) stores the
    vertex colour's alpha: its alpha matters (alpha test or blend) and colour material of
    the diffuse colour gives it (``equation.alpha_from_vertex``)."""
    cs = material.classic_shading
    return cs.use and cs.color_material.use and \
        cs.color_material.mode in ("AMBIENT_AND_DIFFUSE", "DIFFUSE") and \
        (cs.alpha.test or cs.alpha.blend)
