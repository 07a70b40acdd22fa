"""Random lighting states for the pure tests (tests/pure/test_equation.py, test_block_backend.py,
test_fragment.py, test_reference_fragment.py), and their lights in tests/gl_spec.py's form."""

from classic_shading.addon.lighting.state import Camera, Light, LightingState, LightModel, Material


def eye_camera(eye=(0.0, -5.0, 0.0)):
    # Camera at ``eye`` looking down +Y (its local -Z), +Z up: rotation X by 90 degrees.
    M = ((1.0, 0.0, 0.0, eye[0]), (0.0, 0.0, -1.0, eye[1]), (0.0, 1.0, 0.0, eye[2]),
         (0.0, 0.0, 0.0, 1.0))
    return Camera("Camera", M, (-0.36, 0.36, -0.36, 0.36))


def random_light(rng):
    kind = rng.choice(["DIRECTIONAL", "POINT", "SPOT"])
    rand3 = lambda lo, hi: tuple(rng.uniform(lo, hi) for _ in range(3))  # noqa: E731
    rgba = lambda: rand3(0, 1) + (1.0,)  # noqa: E731
    light = Light(f"L{rng.random()}", kind, ambient=rgba(), diffuse=rgba(), specular=rgba(),
                  position=rand3(-4, 4), direction=rand3(-1, 1), spot_direction=rand3(-1, 1),
                  constant_attenuation=rng.uniform(0.2, 2), linear_attenuation=rng.uniform(0, 1),
                  quadratic_attenuation=rng.uniform(0, 1))
    if kind == "SPOT":
        light.spot_cutoff = rng.choice([rng.uniform(1, 89), 90.0])
        light.spot_exponent = rng.choice([0.0, rng.uniform(0, 128)])
    else:
        light.constant_attenuation = 1.0 if kind == "DIRECTIONAL" else light.constant_attenuation
    return light


def random_state(rng, model_name, max_lights=4, specular=((0.7, 0.8, 0.9, 1.0),), **model):
    """1..max_lights random lights, a material of the given specular model, a light model
    with the keywords ``model``."""
    lights = [random_light(rng) for _ in range(rng.randint(1, max_lights))]
    for light in lights:
        if light.type == "DIRECTIONAL":
            light.linear_attenuation = light.quadratic_attenuation = 0.0
    mat = Material("M", emission=(rng.uniform(0, 0.2),) * 3 + (1.0,),
                   ambient=(0.2, 0.3, 0.1, 1.0), diffuse=(0.6, 0.5, 0.9, 1.0),
                   specular=rng.choice(specular),
                   shininess=rng.choice([0.0, 1.0, rng.uniform(0.5, 128)]),
                   specular_model=model_name)
    lm = LightModel(ambient=(0.1, 0.2, 0.3, 1.0), **model)
    return LightingState(lights, [mat], lm, eye_camera()).validate(), mat


def spec_lights(lights):
    return [dict(position=(tuple(L.position) + (1.0,)) if L.positional else
                 (tuple(L.direction) + (0.0,)),
                 ambient=L.ambient, diffuse=L.diffuse, specular=L.specular,
                 spot_direction=L.spot_direction, spot_exponent=L.spot_exponent,
                 spot_cutoff=L.spot_cutoff if L.type == "SPOT" else 180.0,
                 k0=L.constant_attenuation, k1=L.linear_attenuation,
                 k2=L.quadratic_attenuation) for L in lights]
