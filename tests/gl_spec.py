"""An independent, scalar transcription of OpenGL 2.1 section 2.14.1 (lighting), for tests.

Written from the specification's text, sharing no code with the extension: plain floats,
one point at a time. ``x (.) y`` is max(x . y, 0); VP_pli is the unit vector from the vertex
to the light; f_i is 1 when n (.) VP_pli != 0.
"""

import math


def _sub(a, b):
    return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]


def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _unit(a):
    n = math.sqrt(_dot(a, a))
    return [a[0] / n, a[1] / n, a[2] / n]


def _odot(a, b):
    return max(_dot(a, b), 0.0)


def gl_color(P, n, eye, eye_axis, lights, mat, model, phong=False):
    """RGB at point P with unit normal n. ``lights`` are dicts in the spec's terms:
    position (x, y, z, w), ambient/diffuse/specular, spot_direction, spot_exponent,
    spot_cutoff (degrees), k0, k1, k2. ``mat``: emission, ambient, diffuse, specular,
    shininess. ``model``: ambient, local_viewer. Returns (primary, secondary) lists."""
    pri = [mat["emission"][c] + mat["ambient"][c] * model["ambient"][c] for c in range(3)]
    sec = [0.0, 0.0, 0.0]
    for L in lights:
        x, y, z, w = L["position"]
        if w != 0.0:
            VP = _sub([x / w, y / w, z / w], P)
            dist = math.sqrt(_dot(VP, VP))
            VP = _unit(VP)
            att = 1.0 / (L["k0"] + L["k1"] * dist + L["k2"] * dist * dist)
        else:
            VP = _unit([x, y, z])
            att = 1.0
        if L["spot_cutoff"] != 180.0:
            PV = [-VP[0], -VP[1], -VP[2]]
            s = _unit(L["spot_direction"])
            c = _dot(PV, s)
            if c >= math.cos(math.radians(L["spot_cutoff"])):
                spot = max(c, 0.0) ** L["spot_exponent"]
            else:
                spot = 0.0
        else:
            spot = 1.0
        if model["local_viewer"]:
            VPe = _unit(_sub(eye, P))
        else:
            VPe = list(eye_axis)
        nl = _odot(n, VP)
        f = 1.0 if nl != 0.0 else 0.0
        if phong:
            r = [2 * _dot(n, VP) * n[k] - VP[k] for k in range(3)]
            base = _odot(VPe, r)
        else:
            h = _unit([VP[k] + VPe[k] for k in range(3)])
            base = _odot(n, h)
        s_pow = base ** mat["shininess"]
        for c in range(3):
            pri[c] += att * spot * (mat["ambient"][c] * L["ambient"][c]
                                    + nl * mat["diffuse"][c] * L["diffuse"][c])
            sec[c] += att * spot * f * s_pow * mat["specular"][c] * L["specular"][c]
    return pri, sec
