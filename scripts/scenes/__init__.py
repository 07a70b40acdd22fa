"""Scenes built with bpy from nothing, shared by the tests, the demo, the studies and the
benchmarks (no .blend fixtures): builders (the common scenes), v2 (the file format's version 2:
textures, colour material, fog, per-object lights), stability_cases (the stiff and extreme cases
of ``scripts/stability.py``, each with how its tolerance is derived)."""
