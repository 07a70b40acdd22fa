"""Fingerprints of what the generated trees are built from.

Positions, directions and the spot cone reach the trees live (drivers), so they are left
out: moving a light never regenerates anything. ``structure_key``: the whole state (any other
change gives a new one). ``material_key``: one material's tree, which holds a group node per
light of that light's shared part (``addon/trees/light_groups.py``), so it changes only with the
material, the light model, the camera, and which part of each light (``variant``) it uses:
a light's colour changed rebuilds that light's part, not the trees.

``CODE_FINGERPRINT``: the code the trees are built by. Every saved tree and group records it
in its key, so one built by other code is rebuilt, whatever the version number; it is
computed from the builders' source and the modules they import, so no list of files or
version number has to be kept by hand.
"""

from __future__ import annotations

import ast
import hashlib
import os
from dataclasses import fields
from typing import NamedTuple

from .backend import FoldingBackend
from .equation import (
    SHARP_EXPONENT,
    Fragment,
    Surface,
    color_material_targets,
    factors,
    light_reach,
    lit_color,
    rgb,
    scene_fog,
)
from .state import DIRECTIONAL

VECTOR, FLOAT, COLOR = "NodeSocketVector", "NodeSocketFloat", "NodeSocketColor"

LIVE_LIGHT_KEYS = ("position", "direction", "spot_direction", "spot_cutoff")

# The modules that build what a saved file keeps (paths from the extension's root): the
# material trees, the shared light groups, the modifier's tree and the term groups.
TREE_BUILDERS = ("addon/trees/material_builder.py", "addon/trees/light_groups.py",
                 "addon/modifier/modifier_tree.py", "addon/modifier/shading_modifier.py",
                 "node_groups/__init__.py")


def code_modules(root, builders) -> list:
    """``builders`` and every module of the extension they import, directly or through
    others, as sorted '/'-separated paths under ``root``: read from their relative import
    statements (the extension's own), at the top or inside a function."""
    def path_of(parts):
        base = os.path.join(root, *parts)
        for path in (base + ".py", os.path.join(base, "__init__.py")):
            if os.path.isfile(path):
                return os.path.relpath(path, root).replace(os.sep, "/")
        return None

    seen, todo = set(), list(builders)
    while todo:
        rel = todo.pop()
        if rel in seen:
            continue
        seen.add(rel)
        package = rel.split("/")[:-1]  # a module's folder; a package's __init__: itself
        with open(os.path.join(root, *rel.split("/")), encoding="utf-8") as f:
            tree = ast.parse(f.read(), rel)
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.level:
                module = package[:len(package) - node.level + 1] + (
                    node.module.split(".") if node.module else [])
                found = [path_of(module[:i]) for i in range(1, len(module) + 1)]
                found += [path_of(module + [alias.name]) for alias in node.names]
                todo += [path for path in found if path is not None]
    return sorted(seen)


def code_fingerprint(root, builders=TREE_BUILDERS) -> str:
    """A hash of the source of ``code_modules(root, builders)``, names and bytes."""
    h = hashlib.sha1()
    for rel in code_modules(root, builders):
        with open(os.path.join(root, *rel.split("/")), "rb") as f:
            h.update(rel.encode() + b"\0" + f.read() + b"\0")
    return h.hexdigest()[:12]


# this checkout's or installation's own (the extension's root: two folders up)
CODE_FINGERPRINT = code_fingerprint(
    os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))


def fields_of(obj, leave_out=()) -> list:
    """A flat dataclass's fields, sorted by name (what ``sorted(asdict(obj).items())`` gives,
    without its deep copy: this runs at every refresh, for every light and material)."""
    return sorted((f.name, getattr(obj, f.name)) for f in fields(obj)
                  if f.name not in leave_out)


def structure_key(state, extra="") -> str:
    parts = [
        extra,
        repr([fields_of(light, LIVE_LIGHT_KEYS) for light in state.lights]),
        repr([fields_of(m) for m in state.materials]),
        repr(fields_of(state.light_model)),
        repr(state.camera.name if state.camera else None),
        repr(state.fog),  # version 2: fog and which lights reach which object
        repr(state.objects),
        repr(_fog_pruned(state)),  # LINEAR fog that starts beyond the far plane: left out
    ]
    return hashlib.sha1("\n".join(parts).encode()).hexdigest()


class LightVariant(NamedTuple):
    """What a light's shared group must compute for a material (``variant``)."""

    ambient: bool  # its ambient term (always, to show every term)
    diffuse: bool  # its diffuse term
    lobe: str | None  # its specular: None, "gate" (shininess 0), the model [+ " sharp"]
    attenuated: bool  # a positional light's attenuation
    cone: bool  # a spot's cone
    separate: bool  # separate specular colour: the specular its own output
    full: bool  # every term shown, none folded (the material's "full_tree")
    folded: tuple  # per colour (ambient, diffuse, specular): the light's folded into the
    # material's side (the group's constant 1)


def variant(plan, material, separate, full, I_a, I_d, I_s) -> LightVariant:
    """What a light's shared group must compute for a material: everything that decides its
    nodes (the plan's terms and factors, the specular lobe) and its constants (the light's
    colours, or 1 where a colour product was folded into the material's side)."""
    light = plan.light
    lobe = None
    if plan.specular:
        lobe = "gate" if material.shininess == 0.0 else material.specular_model + (
            " sharp" if material.shininess > SHARP_EXPONENT else "")
    folded = (I_a != rgb(light.ambient), I_d != rgb(light.diffuse), I_s != rgb(light.specular))
    a = plan.ambient
    # (positional: this runs per material and light; the fields' order is LightVariant's)
    return LightVariant(full or not (a[0] == 0.0 and a[1] == 0.0 and a[2] == 0.0),
                        plan.diffuse, lobe, plan.attenuated, plan.cone, separate, full, folded)



def light_variants(plans, material, separate, full, k_a, k_d, k_s):
    """Each light's ``variant`` for a material of colours ``k_a``, ``k_d``, ``k_s``, or None
    where a material colour times a light's folds into another product (that part cannot be
    shared: the caller builds it inline). A per-point k (colour material) is never folded."""
    variants = []
    for plan in plans:
        light = plan.light
        I_a, I_d, I_s = rgb(light.ambient), rgb(light.diffuse), rgb(light.specular)
        for k, I in ((k_a, I_a), (k_d, I_d), (k_s, I_s)):
            if isinstance(k, tuple) and factors(k, I) != (k, I):
                return None
        variants.append(variant(plan, material, separate, full, I_a, I_d, I_s))
    return variants

def inputs_of(light, var) -> list:
    """The group's inputs for ``var``: only what its terms read."""
    ambient, diffuse, lobe = var.ambient, var.diffuse, var.lobe
    wanted = [("P", VECTOR, light.type != DIRECTIONAL), ("n", VECTOR, diffuse or lobe),
              ("v", VECTOR, lobe not in (None, "gate")), ("k_a", COLOR, ambient),
              ("k_d", COLOR, diffuse), ("k_s", COLOR, lobe is not None),
              ("n_shiny", FLOAT, lobe not in (None, "gate"))]
    return [(name, kind) for name, kind, on in wanted if on]


def outputs_of(var) -> list:
    return [("color", COLOR)] + ([("specular", COLOR)] if var.separate and var.lobe else [])


def identity(light, var) -> str:
    """The group's identity, saved in files: the variant as a plain tuple (as before it had
    names, so that saved groups keep theirs)."""
    return f"light part|{light.name}|{tuple(var)!r}"


class _Probe(FoldingBackend):
    """Runs the equation on symbols: the expression (as text) is the material tree's
    structure, and each light's part is asked of ``on_part``."""

    def __init__(self, on_part):
        self.on_part = on_part

    def __getattr__(self, name):
        if name.startswith("_") and not name.startswith("__"):
            op = name[1:]
            return lambda *args: _Symbol(f"{op}({', '.join(map(repr, args))})")
        raise AttributeError(name)

    def group(self, name, fn, *args):
        return _Symbol(f"{name}({', '.join(map(repr, args))})")

    def eye_axis(self):
        return _Symbol("eye")

    def camera_position(self):
        return _Symbol("camera")

    def light_part(self, fn, plan, material, separate, full, P, n, view, k_a, I_a, k_d, I_d,
                   k_s, I_s, n_shiny):
        return self.on_part(plan, material, separate, full, P, n, view, k_a, I_a, k_d, I_d,
                            k_s, I_s, n_shiny)


class _Symbol:
    __slots__ = ("text",)

    def __init__(self, text):
        self.text = text

    def __repr__(self):
        return self.text


def trace(state, material, full, on_part=None, users=()):
    """The material tree's structure as text (the equation run on symbols), and the shared
    parts it uses as (plan, variant) pairs, in order. ``on_part(plan, var, I's)`` is called
    for each (to ensure its group). ``users``: the names of the objects drawn with the
    material (light linking: which lights reach, which are switched per object)."""
    parts = []

    def part(plan, mat, separate, full, P, n, view, k_a, I_a, k_d, I_d, k_s, I_s, n_shiny):
        if not full and isinstance(k_a, tuple):
            k_a, I_a = factors(k_a, I_a)
        var = variant(plan, mat, separate, full, I_a, I_d, I_s)
        parts.append((plan, var))
        if on_part is not None:
            on_part(plan, mat, var, I_a, I_d, I_s)
        fed = repr((k_a, k_d, k_s, n_shiny) if any(
            name in ("P", "n") for name, _ in inputs_of(plan.light, var)) else (k_a, I_a))
        sym = _Symbol(f"{identity(plan.light, var)}{fed}")
        return sym, (_Symbol(f"specular of {sym.text}") if len(outputs_of(var)) > 1 else None)

    surface = Surface(P=_Symbol("P"), n=_Symbol("n"), v=lambda: _Symbol("v"),
                      backfacing=_Symbol("backfacing"),
                      color=_Symbol("color") if color_material_targets(material) else None)
    fragment = Fragment(
        texel=(_Symbol("C_t"), _Symbol("A_t")) if material.texture is not None else None,
        distance=_Symbol("fog c") if scene_fog(state) is not None else None)
    lights, switched = light_reach(state, users)
    switches = {name: _Symbol(f"switch {name}") for name in switched}
    text = repr(lit_color(_Probe(part), state, material, surface, full=full,
                          fragment=fragment, lights=lights, switches=switches))
    return text, parts


def material_key(state, material, full=False, extra="", users=()) -> str:
    """A fingerprint of ``material``'s tree (pixel or flat): the material (its texture and
    colour material too), the light model, the camera, the fog and the structure of its
    equation with each light's shared part named, which lights reach its ``users`` and
    which of them are switched per object."""
    text, _ = trace(state, material, full, users=users)
    lights, switched = light_reach(state, users)
    parts = [extra, repr(fields_of(material)), repr(fields_of(state.light_model)),
             repr(state.camera.name if state.camera else None), repr(state.fog),
             repr(_fog_pruned(state)), text,
             repr(None if lights is None else [light.name for light in lights]),
             repr(switched)]
    return hashlib.sha1("\n".join(parts).encode()).hexdigest()


def _fog_pruned(state) -> bool:
    return state.fog is not None and scene_fog(state) is None
