"""Property-based tests (hypothesis): random and hostile values and files never crash,
never reach a file as NaN or infinity, and always give a message that names the culprit.

Each test checks its own count of examples tried once hypothesis is done with it (``tried``):
at least the ``max_examples`` it asked for, the README's figures, whichever tests run.
The counts are printed (run with -s)."""

import copy
import functools
import json
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from classic_shading.addon.lighting import gl_export, gl_import, gl_writers, state as st_
from classic_shading.addon.lighting.state import (
    AlphaTest,
    Blend,
    Camera,
    ColorMaterial,
    Fog,
    Light,
    LightingState,
    LightModel,
    Material,
    ObjectLights,
    StateError,
    Texture,
)

COUNTS = {}
FAST = settings(max_examples=1500, deadline=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])

hostile_float = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64),
    st.sampled_from([0.0, -0.0, 1e-45, 1e-30, 1e30, 3.4e38, -1.0, 128.0, 180.0, 90.0]))
hostile_value = st.one_of(hostile_float, st.none(), st.text(max_size=5), st.booleans(),
                          st.integers(-10, 10),
                          st.lists(hostile_float, min_size=0, max_size=6).map(tuple))
good_rgba = st.tuples(*[st.floats(0, 4)] * 3, st.just(1.0))


def _count(name):
    COUNTS[name] = COUNTS.get(name, 0) + 1


def tried(name, at_least):
    """Around a hypothesis test: after it ran, assert that it tried at least ``at_least``
    examples (counted by ``_count(name)`` in its body), so that a fuzz test cannot pass
    having tried nothing, whichever tests run."""
    def wrap(test):
        @functools.wraps(test)
        def run(*args, **kwargs):
            before = COUNTS.get(name, 0)
            test(*args, **kwargs)
            ran = COUNTS.get(name, 0) - before
            print(f"\nfuzz: {name}: {ran} tried")
            assert ran >= at_least, (name, ran, at_least)
        return run
    return wrap


@tried("validator: hostile light values", 1500)
@FAST
@given(key=st.sampled_from(["ambient", "diffuse", "specular", "position", "direction",
                            "spot_direction", "spot_cutoff", "spot_exponent",
                            "constant_attenuation", "linear_attenuation",
                            "quadratic_attenuation", "type", "fixed_to", "name"]),
       value=hostile_value)
def test_validator_names_the_light_and_key(key, value):
    _count("validator: hostile light values")
    light = Light("Lamp", "SPOT", spot_cutoff=30.0)
    setattr(light, key, value)
    try:
        LightingState([light], [Material("M")]).validate()
    except StateError as exc:
        message = str(exc)
        assert message.startswith(("Lamp:", "<unnamed light>:")) or key == "name", message
        assert key in message, message
    except Exception as exc:  # anything else is a crash
        pytest.fail(f"{type(exc).__name__}: {exc} for {key}={value!r}")


@tried("validator: hostile material values", 1500)
@FAST
@given(key=st.sampled_from(["emission", "ambient", "diffuse", "specular", "shininess",
                            "specular_model", "mode", "flat_rule", "vertex_normals"]),
       value=hostile_value)
def test_validator_names_the_material_and_key(key, value):
    _count("validator: hostile material values")
    mat = Material("Paint")
    setattr(mat, key, value)
    try:
        LightingState([], [mat]).validate()
    except StateError as exc:
        assert str(exc).startswith("Paint:") and key in str(exc), str(exc)
    except Exception as exc:
        pytest.fail(f"{type(exc).__name__}: {exc} for {key}={value!r}")


def _valid_doc():
    return {"schema": "classic-shading.gl-lighting", "version": 1, "frame": "world",
            "axes": "blender", "camera": None,
            "light_model": {"ambient": [0.2, 0.2, 0.2, 1.0]},
            "lights": [{"name": "L", "type": "SPOT", "ambient": [0, 0, 0, 1],
                        "diffuse": [1, 1, 1, 1], "specular": [1, 1, 1, 1],
                        "position": [0, -3, 1, 1], "spot_direction": [0, 1, 0],
                        "spot_cutoff": 30, "spot_exponent": 2}],
            "materials": [{"name": "M", "shininess": 10}]}


def _paths(doc, prefix=()):
    if isinstance(doc, dict):
        for k, v in doc.items():
            yield prefix + (k,)
            yield from _paths(v, prefix + (k,))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            yield prefix + (i,)
            yield from _paths(v, prefix + (i,))


ALL_PATHS = list(_paths(_valid_doc()))
json_value = st.recursive(
    st.one_of(st.none(), st.booleans(), st.integers(-2**40, 2**40),
              st.floats(allow_nan=False, allow_infinity=False), st.text(max_size=8)),
    lambda children: st.one_of(st.lists(children, max_size=4),
                               st.dictionaries(st.text(max_size=6), children, max_size=4)),
    max_leaves=12)


def _mutate(doc, path, action, value):
    """Replace, delete or add to (an extra key, an extra item) the entry at ``path``."""
    parent = doc
    for p in path[:-1]:
        parent = parent[p]
    last = path[-1]
    if action == "replace":
        parent[last] = value
    elif action == "delete":
        if isinstance(parent, list):
            parent.pop(last)
        else:
            del parent[last]
    else:
        target = parent[last]
        if isinstance(target, dict):
            target["extra_key"] = value
        elif isinstance(target, list):
            target.append(value)


def _parse_or_refuse(doc):
    """The importer's reading of ``doc``, or None where it refused it naming a key; any other
    exception fails the test."""
    text = json.dumps(doc)
    try:
        return gl_import.parse(text)
    except gl_import.GLFileError as exc:
        assert exc.key, str(exc)
        return None
    except Exception as exc:
        pytest.fail(f"{type(exc).__name__}: {exc}\n{text}")


def _mutated_and_parsed(doc, path, action, value):
    """``doc`` mutated at ``path``, then read (None where refused naming a key); whatever the
    importer accepts is finite."""
    _mutate(doc, path, action, value)
    parsed = _parse_or_refuse(doc)
    if parsed is not None:
        gl_export.check_finite(parsed)
    return parsed


@tried("importer: mutated files", 1500)
@FAST
@given(path=st.sampled_from(ALL_PATHS), action=st.sampled_from(["replace", "delete", "add"]),
       value=json_value)
def test_importer_refuses_mutated_files_by_key(path, action, value):
    _count("importer: mutated files")
    _mutated_and_parsed(_valid_doc(), path, action, value)


@tried("importer: random bytes", 1500)
@FAST
@given(st.binary(max_size=200))
def test_importer_refuses_garbage(data):
    _count("importer: random bytes")
    try:
        gl_import.parse(data)
    except gl_import.GLFileError:
        pass
    except Exception as exc:
        pytest.fail(f"{type(exc).__name__}: {exc} for {data!r}")


def _camera():
    M = ((1.0, 0.0, 0.0, 0.0), (0.0, 0.0, -1.0, -6.0), (0.0, 1.0, 0.0, 0.0), (0, 0, 0, 1.0))
    return Camera("Camera", M, (-0.36, 0.36, -0.36, 0.36), (64, 64))


finite = st.floats(-1e6, 1e6)
unit_ish = st.tuples(finite, finite, finite).filter(lambda v: math.hypot(*v) > 1e-3)


@st.composite
def states(draw):
    lights = []
    for i in range(draw(st.integers(0, 10))):
        kind = draw(st.sampled_from(["DIRECTIONAL", "POINT", "SPOT"]))
        light = Light(f"L{i}", kind, ambient=draw(good_rgba), diffuse=draw(good_rgba),
                      specular=draw(good_rgba), position=draw(st.tuples(finite, finite, finite)),
                      direction=draw(unit_ish), spot_direction=draw(unit_ish),
                      constant_attenuation=draw(st.floats(0, 10)),
                      linear_attenuation=draw(st.floats(0, 10)),
                      quadratic_attenuation=draw(st.floats(0, 10)))
        if kind == "SPOT":
            light.spot_cutoff = draw(st.one_of(st.floats(0, 90), st.just(90.0)))
            light.spot_exponent = draw(st.floats(0, 1e4))
        lights.append(light)
    materials = [Material(f"M{i}", diffuse=draw(good_rgba), specular=draw(good_rgba),
                          shininess=draw(st.floats(0, 1e7)),
                          mode=draw(st.sampled_from(["FLAT", "GOURAUD", "PIXEL"])),
                          specular_model=draw(st.sampled_from(["PHONG", "BLINN_PHONG"])))
                 for i in range(draw(st.integers(0, 3)))]
    model = LightModel(ambient=draw(good_rgba), local_viewer=draw(st.booleans()),
                       two_side=draw(st.booleans()),
                       color_control=draw(st.sampled_from(["SINGLE_COLOR",
                                                           "SEPARATE_SPECULAR_COLOR"])))
    return LightingState(lights, materials, model, _camera())


@tried("export: random valid states", 400)
@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(state=states(), frame=st.sampled_from(["eye", "world"]),
       axes=st.sampled_from(["blender", "gl"]))
def test_export_of_any_valid_state_is_finite_and_reimports(state, frame, axes):
    _count("export: random valid states")
    doc = gl_export.document(state, frame, axes)
    text = gl_writers.to_json(doc)
    assert "NaN" not in text and "Infinity" not in text
    again = gl_import.parse(text)  # what we write, we read
    assert len(again["lights"]) == len(doc["lights"])
    for form in ("c", "glsl"):
        try:
            out = gl_writers.WRITERS[form](copy.deepcopy(doc))
            assert "nan" not in out.lower().replace("nanoseconds", "")
        except gl_export.ExportError as exc:
            assert form == "c" and len(doc["lights"]) > 8, str(exc)


@tried("import operator: hostile files", 60)
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                               HealthCheck.function_scoped_fixture])
@given(path=st.sampled_from(ALL_PATHS), value=json_value)
def test_hostile_files_through_the_import_operator_change_nothing(bpy_clean, tmp_path, path,
                                                                   value):
    from scenes import builders as scenes

    _count("import operator: hostile files")
    bpy = bpy_clean
    if "Sphere" not in bpy.data.objects:
        scenes.three_lights_scene()
    doc = _valid_doc()
    parent = doc
    for p in path[:-1]:
        parent = parent[p]
    parent[path[-1]] = value
    file = tmp_path / "hostile.json"
    file.write_text(json.dumps(doc))
    before = {o.name: tuple(o.location) for o in bpy.data.objects}
    before_lights = {lt.name: tuple(lt.classic_shading.diffuse) for lt in bpy.data.lights}
    try:
        bpy.ops.import_scene.classic_gl_lighting(filepath=str(file))
    except RuntimeError as exc:
        assert "Nothing changed" in str(exc)
        assert {o.name: tuple(o.location) for o in bpy.data.objects} == before
        assert {lt.name: tuple(lt.classic_shading.diffuse) for lt in bpy.data.lights} == \
            before_lights
    for lt in bpy.data.lights:
        assert all(np.isfinite(lt.classic_shading.diffuse))


# --- version 2 -------------------------------------------------------------------------

def _valid_doc_v2():
    doc = _valid_doc()
    doc["version"] = 2
    doc["materials"][0]["texture"] = {"image": "tex/M.png", "uv_map": "UVMap",
                                      "env_mode": "BLEND", "env_color": [0.1, 0.2, 0.3, 1],
                                      "filter": "NEAREST", "wrap": "CLAMP_TO_EDGE",
                                      "format": "RGB"}
    doc["materials"][0]["color_material"] = {"mode": "SPECULAR", "attribute": "Col"}
    doc["fog"] = {"mode": "LINEAR", "density": 0.5, "start": 1, "end": 7,
                  "color": [0.5, 0.5, 0.6, 1], "distance": "EYE_RADIAL"}
    doc["objects"] = [{"name": "Cube", "materials": ["M"], "lights": []}]
    return doc


ALL_PATHS_V2 = list(_paths(_valid_doc_v2()))


@tried("importer: mutated version-2 files", 1500)
@FAST
@given(path=st.sampled_from(ALL_PATHS_V2),
       action=st.sampled_from(["replace", "delete", "add"]), value=json_value)
def test_importer_refuses_mutated_v2_files_by_key(path, action, value):
    _count("importer: mutated version-2 files")
    parsed = _mutated_and_parsed(_valid_doc_v2(), path, action, value)
    if parsed is None:
        return
    for m in parsed["materials"]:  # an accepted texture path stays inside the file's folder
        if m.get("texture"):
            assert not m["texture"]["image"].startswith("/") and \
                ".." not in m["texture"]["image"].replace("\\", "/").split("/")


name = st.text(st.characters(codec="utf-8", exclude_categories=("Cs",)), min_size=1,
               max_size=12).filter(lambda s: s.strip())


@st.composite
def states_v2(draw):
    state = draw(states())
    for m in state.materials:
        if draw(st.booleans()):
            m.texture = Texture(draw(name), uv_map=draw(st.one_of(st.just(""), name)),
                                env_mode=draw(st.sampled_from(st_.TEXTURE_ENV_MODES)),
                                env_color=draw(good_rgba),
                                filter=draw(st.sampled_from(st_.TEXTURE_FILTERS)),
                                wrap=draw(st.sampled_from(st_.TEXTURE_WRAPS)),
                                format=draw(st.sampled_from(st_.TEXTURE_FORMATS)))
        if draw(st.booleans()):
            m.color_material = ColorMaterial(draw(name), draw(st.sampled_from(
                st_.COLOR_MATERIAL_MODES)))
    if draw(st.booleans()):
        mode = draw(st.sampled_from(st_.FOG_MODES))
        start = draw(st.floats(-1e6, 1e6))
        end = draw(st.floats(-1e6, 1e6).filter(  # distinct as OpenGL receives them
            lambda e: np.float32(e) != np.float32(start)))
        state.fog = Fog(mode, draw(st.floats(0, 1e6)), start, end, draw(good_rgba),
                        draw(st.sampled_from(st_.FOG_DISTANCES)))
    names = [light.name for light in state.lights]
    for i in range(draw(st.integers(0, 3))):
        lights = draw(st.lists(st.sampled_from(names), unique=True)) if names else []
        mats = [m.name for m in state.materials]
        state.objects.append(ObjectLights(f"O{i}", tuple(lights), tuple(draw(
            st.lists(st.sampled_from(mats), unique=True)) if mats else ())))
    return state


def _nonfinite_literals(source):
    """NaN or infinity written as a number in GLSL or C ``source``, outside comments (a user's
    name, 'INF' or 'banana', may stand in a comment; identifiers are prefixed classic_)."""
    import re

    code = re.sub(r"/\*.*?\*/", " ", re.sub(r"//[^\n]*", " ", source), flags=re.S)
    return re.findall(r"(?<![\w.])[-+]?(?:nan|inf(?:inity)?)(?!\w)", code, re.I)


def test_the_nonfinite_literal_check_finds_them():
    """The check above can fail: a NaN or infinity written as a number is found, a name in a
    comment or inside an identifier is not."""
    assert _nonfinite_literals("float a = inf; vec3 b = vec3(-NaN, 1.0, +Infinity);") == \
        ["inf", "-NaN", "+Infinity"]
    assert _nonfinite_literals("// attribute INF\n/* banana */ int classic_inf_nan = 1;") == []


def _images_of(state):
    """The PNG path each texture image is written to (what the exporter's caller names)."""
    return {m.texture.image: f"t{i}.png" for i, m in enumerate(state.materials)
            if m.texture is not None}


def _reads_back_exactly(doc):
    """The document's JSON reads back to the same document, and writes the same text."""
    text = gl_writers.to_json(doc)
    again = _without_defaults(gl_import.parse(text))
    assert again == doc
    assert gl_writers.to_json(again) == text


def _without_defaults(doc):
    """A parsed document as it was written: the keys parse() adds as null removed."""
    out = copy.deepcopy(doc)
    for m in out["materials"]:
        for key in ("texture", "color_material", "alpha_test", "blend"):
            if m.get(key) is None:
                m.pop(key, None)
    return out


@tried("export: random valid version-2 states", 400)
@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(state=states_v2(), frame=st.sampled_from(["eye", "world"]),
       axes=st.sampled_from(["blender", "gl"]))
def test_v2_export_reimports_exactly(state, frame, axes):
    """Whatever valid state is written reads back to the same document, and writing what was
    read gives the same text: the file's round trip is exact."""
    _count("export: random valid version-2 states")
    doc = gl_export.document(state, frame, axes, images=_images_of(state))
    has_v2 = any(m.texture or m.color_material for m in state.materials) or state.fog or \
        doc.get("objects")
    assert doc["version"] == (2 if has_v2 else 1)
    _reads_back_exactly(doc)
    glsl = gl_writers.to_glsl(copy.deepcopy(doc))
    assert _nonfinite_literals(glsl) == [], _nonfinite_literals(glsl)


# --- version 3: the alpha test and blending ----------------------------------------------

def _valid_doc_v3():
    doc = _valid_doc_v2()
    doc["version"] = 3
    doc["materials"][0]["alpha_test"] = {"func": "GEQUAL", "ref": 0.5}
    doc["materials"][0]["blend"] = {"src": "SRC_ALPHA", "dst": "ONE_MINUS_SRC_ALPHA"}
    return doc


ALL_PATHS_V3 = list(_paths(_valid_doc_v3()))


@tried("importer: mutated version-3 files", 1500)
@FAST
@given(path=st.sampled_from(ALL_PATHS_V3),
       action=st.sampled_from(["replace", "delete", "add"]), value=json_value)
def test_importer_refuses_mutated_v3_files_by_key(path, action, value):
    """Whatever a mutated version-3 file holds, it is read (finite, its alpha keys of the
    format's values) or refused naming a key."""
    _count("importer: mutated version-3 files")
    parsed = _mutated_and_parsed(_valid_doc_v3(), path, action, value)
    if parsed is None:
        return
    for m in parsed["materials"]:
        test, blend = m.get("alpha_test"), m.get("blend")
        assert test is None or (test["func"] in st_.ALPHA_FUNCS and math.isfinite(test["ref"]))
        assert blend is None or blend == {"src": "SRC_ALPHA", "dst": "ONE_MINUS_SRC_ALPHA"}
    if any(m.get("alpha_test") or m.get("blend") for m in parsed["materials"]):
        assert parsed["version"] == 3  # a version-3 key is never read from an older file


@st.composite
def states_v3(draw):
    state = draw(states_v2())
    for m in state.materials:
        if draw(st.booleans()):
            m.alpha_test = AlphaTest(draw(st.sampled_from(st_.ALPHA_FUNCS)),
                                     draw(st.one_of(st.floats(-1e30, 1e30),
                                                    st.floats(0, 1))))
        if draw(st.booleans()):
            m.blend = Blend()
    return state


@tried("export: random valid version-3 states", 400)
@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(state=states_v3(), frame=st.sampled_from(["eye", "world"]),
       axes=st.sampled_from(["blender", "gl"]))
def test_v3_export_reimports_exactly(state, frame, axes):
    """A valid state with alpha writes version 3 (and only then), its reference clamped to
    [0, 1] as glAlphaFunc keeps it, and reads back to the same document and text."""
    _count("export: random valid version-3 states")
    images = _images_of(state)
    doc = gl_export.document(state, frame, axes, images=images)
    has_v3 = any(m.alpha_test or m.blend for m in state.materials)
    assert (doc["version"] == 3) == has_v3
    for m, entry in zip(state.materials, doc["materials"]):
        if m.alpha_test is not None:
            ref = entry["alpha_test"]["ref"]  # the float32 glAlphaFunc receives
            assert 0.0 <= ref <= 1.0 and np.float32(ref) == np.float32(
                min(max(m.alpha_test.ref, 0.0), 1.0))
    _reads_back_exactly(doc)
    for form in (gl_writers.to_glsl(copy.deepcopy(doc)), gl_writers.to_c(
            copy.deepcopy(doc), keep_strongest=True,
            textures={path: np.zeros((1, 1, 4), np.uint8) for path in images.values()})):
        assert _nonfinite_literals(form) == [], _nonfinite_literals(form)
