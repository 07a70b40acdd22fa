"""The classic preset tables: OpenGL materials and OpenGL's light defaults, and the text of
the preset files made from them (pure data, no bpy; ``addon/interface/presets.py`` finds,
applies and writes them through Blender's preset system).

The material table is the widely reproduced one of F. Devernay, "OpenGL/VRML Materials"
(http://devernay.free.fr/cours/opengl/materials.html), whose numbers come from the SGI
``teapots.c`` demo (Mark J. Kilgard, 1994); its shininess is a fraction to multiply by 128.
Pewter is not in that table: it comes from the same family of values as published in
McReynolds and Blythe, SIGGRAPH '98/'99 course notes "Advanced Graphics Programming
Techniques Using OpenGL", table "Parameters for Common Materials" (shininess 9.84615). The
published tables give no alpha; the presets use 1.
"""

MATERIAL_SUBDIR = "classic_shading/material"
LIGHT_SUBDIR = "classic_shading/light"

DEVERNAY = "Devernay, OpenGL/VRML Materials (SGI teapots.c)"
MCREYNOLDS = "McReynolds & Blythe, Advanced Graphics Programming Techniques Using OpenGL"

# name: (ambient RGB, diffuse RGB, specular RGB, shininess as published, fraction of 128?, source)
MATERIALS = {
    "Emerald": ((0.0215, 0.1745, 0.0215), (0.07568, 0.61424, 0.07568),
                (0.633, 0.727811, 0.633), 0.6),
    "Jade": ((0.135, 0.2225, 0.1575), (0.54, 0.89, 0.63), (0.316228, 0.316228, 0.316228), 0.1),
    "Obsidian": ((0.05375, 0.05, 0.06625), (0.18275, 0.17, 0.22525),
                 (0.332741, 0.328634, 0.346435), 0.3),
    "Pearl": ((0.25, 0.20725, 0.20725), (1.0, 0.829, 0.829), (0.296648, 0.296648, 0.296648),
              0.088),
    "Ruby": ((0.1745, 0.01175, 0.01175), (0.61424, 0.04136, 0.04136),
             (0.727811, 0.626959, 0.626959), 0.6),
    "Turquoise": ((0.1, 0.18725, 0.1745), (0.396, 0.74151, 0.69102),
                  (0.297254, 0.30829, 0.306678), 0.1),
    "Brass": ((0.329412, 0.223529, 0.027451), (0.780392, 0.568627, 0.113725),
              (0.992157, 0.941176, 0.807843), 0.21794872),
    "Bronze": ((0.2125, 0.1275, 0.054), (0.714, 0.4284, 0.18144),
               (0.393548, 0.271906, 0.166721), 0.2),
    "Chrome": ((0.25, 0.25, 0.25), (0.4, 0.4, 0.4), (0.774597, 0.774597, 0.774597), 0.6),
    "Copper": ((0.19125, 0.0735, 0.0225), (0.7038, 0.27048, 0.0828),
               (0.256777, 0.137622, 0.086014), 0.1),
    "Gold": ((0.24725, 0.1995, 0.0745), (0.75164, 0.60648, 0.22648),
             (0.628281, 0.555802, 0.366065), 0.4),
    "Silver": ((0.19225, 0.19225, 0.19225), (0.50754, 0.50754, 0.50754),
               (0.508273, 0.508273, 0.508273), 0.4),
    "Black Plastic": ((0.0, 0.0, 0.0), (0.01, 0.01, 0.01), (0.50, 0.50, 0.50), 0.25),
    "Cyan Plastic": ((0.0, 0.1, 0.06), (0.0, 0.50980392, 0.50980392),
                     (0.50196078, 0.50196078, 0.50196078), 0.25),
    "Green Plastic": ((0.0, 0.0, 0.0), (0.1, 0.35, 0.1), (0.45, 0.55, 0.45), 0.25),
    "Red Plastic": ((0.0, 0.0, 0.0), (0.5, 0.0, 0.0), (0.7, 0.6, 0.6), 0.25),
    "White Plastic": ((0.0, 0.0, 0.0), (0.55, 0.55, 0.55), (0.70, 0.70, 0.70), 0.25),
    "Yellow Plastic": ((0.0, 0.0, 0.0), (0.5, 0.5, 0.0), (0.60, 0.60, 0.50), 0.25),
    "Black Rubber": ((0.02, 0.02, 0.02), (0.01, 0.01, 0.01), (0.4, 0.4, 0.4), 0.078125),
    "Cyan Rubber": ((0.0, 0.05, 0.05), (0.4, 0.5, 0.5), (0.04, 0.7, 0.7), 0.078125),
    "Green Rubber": ((0.0, 0.05, 0.0), (0.4, 0.5, 0.4), (0.04, 0.7, 0.04), 0.078125),
    "Red Rubber": ((0.05, 0.0, 0.0), (0.5, 0.4, 0.4), (0.7, 0.04, 0.04), 0.078125),
    "White Rubber": ((0.05, 0.05, 0.05), (0.5, 0.5, 0.5), (0.7, 0.7, 0.7), 0.078125),
    "Yellow Rubber": ((0.05, 0.05, 0.0), (0.5, 0.5, 0.4), (0.7, 0.7, 0.04), 0.078125),
    # Not in Devernay's table; GL_SHININESS 9.84615 = 128 / 13 as published.
    "Pewter": ((0.105882, 0.058824, 0.113725), (0.427451, 0.470588, 0.541176),
               (0.333333, 0.333333, 0.521569), 9.84615 / 128.0),
}
MATERIAL_SOURCES = {name: (MCREYNOLDS if name == "Pewter" else DEVERNAY) for name in MATERIALS}

# glLight defaults (OpenGL 2.1, table 6.10): GL_LIGHT0 has white diffuse and specular, the
# others black; all have black ambient, attenuation (1, 0, 0) and spot exponent 0.
LIGHTS = {
    "GL_LIGHT0": {"ambient": (0.0, 0.0, 0.0, 1.0), "diffuse": (1.0, 1.0, 1.0, 1.0),
                  "specular": (1.0, 1.0, 1.0, 1.0)},
    "GL_LIGHT1-7": {"ambient": (0.0, 0.0, 0.0, 1.0), "diffuse": (0.0, 0.0, 0.0, 1.0),
                    "specular": (0.0, 0.0, 0.0, 1.0)},
}
for _v in LIGHTS.values():
    _v.update(constant_attenuation=1.0, linear_attenuation=0.0, quadratic_attenuation=0.0,
              spot_exponent=0.0)

MATERIAL_KEYS = ("emission", "ambient", "diffuse", "specular", "shininess")
LIGHT_KEYS = ("ambient", "diffuse", "specular", "constant_attenuation", "linear_attenuation",
              "quadratic_attenuation", "spot_exponent")


def material_values(name):
    """The classic settings of a table material: RGBA colours (alpha 1), shininess 0..128."""
    ambient, diffuse, specular, fraction = MATERIALS[name]
    return {"emission": (0.0, 0.0, 0.0, 1.0), "ambient": tuple(ambient) + (1.0,),
            "diffuse": tuple(diffuse) + (1.0,), "specular": tuple(specular) + (1.0,),
            "shininess": round(fraction * 128.0, 6)}


def file_name(name):
    """The preset file's name: spaces become underscores (Blender shows them as spaces)."""
    return name.replace(" ", "_") + ".py"


def _text(owner, keys, values, comment):
    lines = [f"# {line}" for line in comment] + [
        "import bpy", f"cs = bpy.context.{owner}.classic_shading", ""]
    for key in keys:
        value = values[key]
        lines.append(f"cs.{key} = {tuple(value)!r}" if isinstance(value, tuple)
                     else f"cs.{key} = {value!r}")
    return "\n".join(lines) + "\n"


def material_preset_text(name):
    fraction = MATERIALS[name][3]
    how = (f"{fraction} x 128" if name != "Pewter" else "9.84615 as published")
    return _text("material", MATERIAL_KEYS, material_values(name), [
        f"Classic Shading material preset: {name}",
        f"glMaterial ambient, diffuse, specular; shininess {how}.",
        f"Source: {MATERIAL_SOURCES[name]}.",
        "Generated by classic_shading.addon.interface.presets.write_shipped_presets()."])


def light_preset_text(name):
    return _text("light", LIGHT_KEYS, LIGHTS[name], [
        f"Classic Shading light preset: {name} (OpenGL's glLight defaults).",
        "Generated by classic_shading.addon.interface.presets.write_shipped_presets()."])


def shipped_files():
    """{path relative to presets/: text} for every shipped preset."""
    files = {}
    for name in MATERIALS:
        files[f"{MATERIAL_SUBDIR}/{file_name(name)}"] = material_preset_text(name)
    for name in LIGHTS:
        files[f"{LIGHT_SUBDIR}/{file_name(name)}"] = light_preset_text(name)
    return files
