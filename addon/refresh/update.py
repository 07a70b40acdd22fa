"""Making and refreshing classic materials: validate everything first, then change.

Used by the operator ``classic_shading.update_materials``, by the automatic refresh and by
the command-line scripts, so that all three do exactly the same thing.
"""

from __future__ import annotations

import sys

from ..lighting.tree_keys import CODE_FINGERPRINT, material_key, structure_key
from ..modifier import instances, shading_modifier
from ..scene import gather as gather_mod, instance_sources, manifest
from ..scene.gather import renders  # noqa: F401  (operators select objects with it)
from ..trees import fragment_nodes, heatmap_tree, light_groups
from ..trees.material_builder import build_material_tree
from . import bake as bake_mod, refresh_guard

TREE_KEY = "classic_shading_signature"  # the custom property holding a tree's key
VERSION = manifest.version()  # the trees' and exported files' version


def scene_materials(scene, view_layer=None, selected_only=False, context=None):
    """Materials on the scene's rendered objects (or the selected ones)."""
    found = {}
    if selected_only and context is not None:
        objects = [o for o in context.selected_objects if gather_mod.renders(o, view_layer)]
    else:
        objects = gather_mod.drawn_objects(scene, view_layer)
    for obj in objects:
        for slot in getattr(obj, "material_slots", ()):
            if slot.material is not None:
                found[slot.material.name] = slot.material
    return [found[k] for k in sorted(found)]


def _context_scene():
    import bpy

    return bpy.context.scene


def _context_view_layer():
    import bpy

    return bpy.context.view_layer


_keys = {}  # (state's structure key, material, full, heatmap) -> tree key: light moves reuse them


def tree_key(gathered, name, full=False, structure=None, heatmap="") -> str:
    """What material ``name``'s tree is built from (``tree_keys.material_key``): a change to
    another material, or to a light's colours, leaves it as it is. ``structure``: the
    state's ``structure_key``, when the caller has it (the keys are kept by it).
    ``heatmap``: heatmap_tree.key_of(material) ('' for every tree without one)."""
    import bpy

    state = gathered.state
    structure = structure or structure_key(state)
    # light linking: which lights reach the material's objects, which are switched per object
    users = tuple(fragment_nodes.users(bpy.data.materials[name])) \
        if state.objects and name in bpy.data.materials else ()
    cache = (structure, name, full, heatmap, users)
    key = _keys.get(cache)
    if key is None:
        material = state.material(name)
        extra = f"{VERSION} {CODE_FINGERPRINT} full={full}{heatmap}"
        if material.mode == "GOURAUD":  # colours from the modifier: no light in the tree
            key = structure_key(type(state)(lights=[], materials=[material],
                                            light_model=state.light_model,
                                            camera=state.camera, fog=state.fog),
                                extra=extra + " gouraud")
        else:
            key = material_key(state, material, full, extra=extra, users=users)
        if len(_keys) > 4096:
            _keys.clear()
        _keys[cache] = key
    return key


def update_materials(scene, targets=None, view_layer=None, warnings=None, refused=None):
    """Make ``targets`` classic (all classic materials when None) and regenerate the trees.

    Raises StateError (naming the light, material and value) before changing anything when
    the lighting state is invalid: lights and materials are shared, so a bad value in one
    would half-update every object that uses it. An object whose own data cannot be lit
    (``plan_bakes``: a linked or shared mesh, a user attribute with one of the extension's
    names, ...) is refused alone: the others are updated, it keeps everything it had (its
    attributes, modifiers, and the materials no updated object uses), and its one-line
    message goes to ``warnings`` (or stderr when None; ``refusal_message``), and (object,
    error) to ``refused``. A linked material is skipped the same way (it cannot be changed).
    A scene made classic gets the OpenGL look unless the user has chosen their view
    (``look.adopt``). Returns the list of materials updated.
    """
    if view_layer is None:
        view_layer = scene.view_layers[0] if scene != _context_scene() else _context_view_layer()
    refresh_guard.forget_baked()  # which objects the numpy bake lights may change
    with refresh_guard.suspended():
        view_layer.update()  # matrix_world of objects moved since the last evaluation
    current = gather_mod.classic_materials(scene, view_layer)
    targets = list(current) if targets is None else list(targets)
    refused = [] if refused is None else refused
    for mat in [m for m in targets if m.library is not None]:
        refused.append((mat, gather_mod.StateError(
            mat.name, "library", mat.library.filepath,
            "is linked from another file and cannot be changed")))
    targets = [m for m in targets if m.library is None]
    wanted = {m.name: m for m in current}
    wanted.update({m.name: m for m in targets})
    mats = [wanted[k] for k in sorted(wanted)]
    from ..scene import settings

    changed = [m for m in targets if not m.classic_shading.use]
    before = {m.name: m.classic_shading.mode for m in changed}

    def restore(materials):
        for mat in materials:  # refused: leave the materials as they were
            mat.classic_shading.use = False
            mat.classic_shading.mode = before[mat.name]

    with refresh_guard.suspended():
        for mat in changed:  # made classic now: in the preferred mode, unless one was chosen
            mat.classic_shading.use = True
            if mat.classic_shading.mode == "PIXEL":
                mat.classic_shading.mode = settings.get().default_mode
        try:
            gathered = gather_mod.gather(scene, view_layer, materials=mats)  # validates
            write_helpers(scene, view_layer, warnings)  # instances' meshes of their own
            # an object whose bake is current (same fingerprint) is not baked again
            bakes = plan_bakes(scene, gathered, view_layer, warnings=warnings, refused=refused)
        except Exception:
            restore(changed)
            raise
        if refused:  # their own materials stay as they were, trees included
            alone = _materials_only_on(scene, view_layer, {
                o.name for o, _ in refused if hasattr(o, "material_slots")})
            restore([m for m in changed if m.name in alone])
            targets = [m for m in targets if m.name not in alone]
        groups = light_groups.SharedGroups(gathered, VERSION)
        structure = structure_key(gathered.state)
        for mat in targets:
            full = mat.classic_shading.full_tree
            build_material_tree(mat, gathered, VERSION, full=full, groups=groups)
            mat.node_tree[TREE_KEY] = tree_key(gathered, mat.name, full, structure,
                                                    heatmap_tree.key_of(mat))
        # the lights' shared groups that other materials use: current too; unused: removed
        light_groups.sync(gathered, mats, VERSION, groups, built=targets)
        write_bakes(bakes)
        # light linking: each object's switches for the trees it shares with others
        fragment_nodes.set_unlit_properties(gathered.state, [
            o for o in scene.objects if o.type != "LIGHT" and o.library is None
            and getattr(o, "material_slots", None)])
        if targets:  # the scene is classic now: show it as OpenGL would, unless the user chose
            from . import look

            look.adopt(scene)
    _tell([refusal_message(exc) for _, exc in refused], warnings)
    return targets


def refusal_message(exc) -> str:
    """The one line that says an object (or linked material) was left out, and why."""
    return f"Classic Shading: skipped, left as it was: {exc}"


def _tell(notes, warnings):
    if warnings is not None:
        warnings.extend(notes)
    else:
        for note in notes:  # never silent: a caller without a list reads stderr
            print(note, file=sys.stderr)


def _materials_only_on(scene, view_layer, names):
    """Names of the materials that only the objects ``names`` use (of the rendered ones)."""
    on_refused, elsewhere = set(), set()
    for obj in gather_mod.rendered_objects(scene, view_layer):
        for slot in getattr(obj, "material_slots", ()):
            if slot.material is not None:
                (on_refused if obj.name in names else elsewhere).add(slot.material.name)
    return on_refused - elsewhere


def write_helpers(scene, view_layer, warnings=None):
    """Make, update or remove the helpers that light collection instances where they are
    drawn (``instances.plan_helpers``); the view layer is evaluated again after a change."""
    depsgraph = view_layer.depsgraph
    plans = instances.plan_helpers(scene, view_layer, depsgraph, warnings)
    if plans:
        for plan in plans:
            plan.write()
        view_layer.update()


def bake_objects(scene, view_layer=None, objects=None, warnings=None, refused=None):
    """Bake the flat and Gouraud lighting of ``objects`` (every object that needs it when
    None); all are computed before any is written. An object that cannot hold a bake is
    left as it was and reported (``refused`` receives (object, StateError); its message goes
    to ``warnings``, or stderr). Returns the objects baked."""
    view_layer = view_layer or _context_view_layer()
    refresh_guard.forget_baked()  # baked for good: the next move refreshes (and records)
    with refresh_guard.suspended():
        view_layer.update()
    gathered = gather_mod.gather(scene, view_layer)
    refused = [] if refused is None else refused
    with refresh_guard.suspended():
        bakes = plan_bakes(scene, gathered, view_layer, objects=objects, force=True,
                           warnings=warnings, use_modifier=False, refused=refused)
        write_bakes(bakes)
    _tell([refusal_message(exc) for _, exc in refused], warnings)
    return [b.obj for b, _ in bakes]


def plan_bakes(scene, gathered, view_layer, objects=None, force=False, warnings=None,
               use_modifier=True, refused=None):
    """(bake, key) for every object whose bake is out of date (all of them when ``force``).

    With ``use_modifier``, Gouraud and flat objects get the Classic Shading modifier
    (``shading_modifier.py``: Blender lights them at evaluation) instead of a numpy bake,
    and an object whose modifier has no job left loses it; without, everything is baked in
    numpy onto the mesh (``classic_shading.bake_gouraud``: a permanent attribute).

    An object whose own data cannot be lit (StateError naming it: linked, shared, a user
    attribute or modifier with the extension's name, a topology the numpy bake cannot
    store) is planned nothing: it goes to ``refused`` as (object, error), or is raised when
    ``refused`` is None. An object that is not a mesh (curves, text) is skipped with a
    warning: it renders black in those modes."""
    depsgraph = view_layer.depsgraph
    if depsgraph is None:  # just after a file is loaded (load_post, background mode)
        with refresh_guard.suspended():
            view_layer.update()
        depsgraph = view_layer.depsgraph
    out = []
    candidates = objects if objects is not None else gather_mod.drawn_objects(
        scene, view_layer, depsgraph)
    fragment_nodes.check_vertex_colors(candidates, gathered.state)  # NaN refused first
    unevaluated = instance_sources.unevaluated(gather_mod.rendered_objects(scene, view_layer),
                                               view_layer)
    for obj in sorted(candidates, key=lambda o: o.name):
        try:
            planned = _plan_object(obj, gathered, depsgraph, force, warnings, use_modifier,
                                   numpy_only=obj.name in unevaluated)
        except gather_mod.StateError as exc:
            if refused is None:
                raise
            refused.append((obj, exc))
            continue
        if planned is not None:
            out.append(planned)
    return out


def _plan_object(obj, gathered, depsgraph, force, warnings, use_modifier, numpy_only=False):
    """``plan_bakes``' (bake, key) for one object, or None: nothing to do. ``numpy_only``:
    an object drawn only by a particle system from outside the view layer, whose mesh
    Blender draws unevaluated there: what the modifier would store goes on the mesh."""
    lit = [s.material for s in getattr(obj, "material_slots", ())
           if s.material is not None and bake_mod.needs_bake(s.material)]
    if lit and all(bake_mod.pixel_own_normals(m) for m in lit) and (
            obj.type != "MESH" or obj.library is not None or
            getattr(obj, "override_library", None) is not None or obj.data.library is not None):
        # per-pixel alone where nothing can be stored: the tree's fallback, the renderer's
        # shading normal (a mesh's packed normals; a curve's or a text's own)
        if obj.type == "MESH" and warnings is not None:
            warnings.append(f"{obj.name}: linked from another file: per-pixel lights it with "
                            "the renderer's shading normal, not exactly Blender's corner "
                            "normals (make it local for those)")
        return None
    modifier = shading_modifier.plan(obj, gathered, depsgraph, VERSION,
                                     instances.source_of(obj, depsgraph, warnings)) \
        if obj.type == "MESH" and not numpy_only else None
    if use_modifier and not numpy_only:
        if modifier is not None:
            if force or not modifier.current() or obj.get(bake_mod.KEY) != modifier.key:
                return modifier, modifier.key
            return None
        if shading_modifier.ours(obj):
            return shading_modifier.RemovePlan(obj), None
    elif modifier is not None and modifier.current():
        bake_mod.check_bakeable(obj)  # shared or linked meshes hold no bake
        copied = bake_mod.copy_bake(obj, gathered, depsgraph)
        if copied is not None:  # already lit by the modifier: copied, not lit again
            return copied, obj.get(bake_mod.KEY)
    if not bake_mod.wants_bake(obj):
        return None
    if obj.type != "MESH":
        if warnings is not None:
            warnings.append(
                f"{obj.name}: a {obj.type.lower()} object cannot hold flat or Gouraud "
                "lighting (it renders black); convert it to a mesh or use per-pixel mode")
        return None
    try:
        prepared = bake_mod.prepare(obj, gathered, depsgraph)
    except gather_mod.StateError as exc:
        if not (lit and all(bake_mod.pixel_own_normals(m) for m in lit)):
            raise
        # per-pixel alone, its split or custom normals beyond the numpy bake (modifiers that
        # change the topology, 4.2): the renderer's normal, and nothing stale left stored
        if warnings is not None:
            warnings.append(f"per-pixel lights {obj.name} with the renderer's shading "
                            "normal, not exactly its corner normals, which Blender 4.2 gives "
                            f"only to the numpy bake, which cannot store them: {exc}")
        return (bake_mod.Bake(obj), None) if obj.data.get(bake_mod.OWN) else None
    key = prepared.key()
    if numpy_only and shading_modifier.ours(obj):
        force = True  # (the modifier goes: its attributes are the bake's now)
    if not force and obj.get(bake_mod.KEY) == key:
        return None
    b = prepared.plan()
    if b is not None and numpy_only and shading_modifier.ours(obj):
        b = _Instead(b)
    return None if b is None else (b, key)


class _Instead:
    """A numpy bake in place of the object's modifier (an object drawn only by a particle
    system from outside the view layer: Blender draws its mesh unevaluated there)."""

    def __init__(self, bake):
        self.bake, self.obj = bake, bake.obj

    def write(self):
        shading_modifier.remove(self.obj)
        self.bake.write()


def write_bakes(bakes):
    for b, key in bakes:
        b.write()
        if key is not None:
            b.obj[bake_mod.KEY] = key


def refresh(scene, view_layer=None):
    """Regenerate stale trees and re-bake stale objects (the automatic refresh). Returns
    the messages of the objects refused (each left as it was; ``plan_bakes``)."""
    view_layer = view_layer or (scene.view_layers[0] if scene != _context_scene()
                                else _context_view_layer())
    with refresh_guard.suspended():  # evaluated now: a file opened first has no depsgraph yet
        view_layer.update()
    notes = []
    stale = stale_materials(scene, view_layer)
    if stale:
        update_materials(scene, stale, view_layer, warnings=notes)
    gathered = gather_mod.gather(scene, view_layer)
    refused = []
    with refresh_guard.suspended():
        write_helpers(scene, view_layer, notes)
        if not stale:  # a light's colours: its shared groups, not the trees
            light_groups.sync(gathered, gather_mod.classic_materials(scene, view_layer),
                              VERSION)
        write_bakes(plan_bakes(scene, gathered, view_layer, refused=refused))
    for message in [refusal_message(exc) for _, exc in refused]:
        if message not in notes:
            notes.append(message)
    return notes


def stale_materials(scene, view_layer=None):
    """Classic materials whose tree was made for another state than the scene's now."""
    mats = gather_mod.classic_materials(scene, view_layer)
    if not mats:
        return []
    gathered = gather_mod.gather(scene, view_layer, materials=mats)
    structure = structure_key(gathered.state)
    return [m for m in mats if m.library is None and (
        m.node_tree is None or m.node_tree.get(TREE_KEY) != tree_key(
            gathered, m.name, m.classic_shading.full_tree, structure, heatmap_tree.key_of(m)))]
