"""Classic Shading: the extension's entry point.

Blender loads this file as the package next to ``blender_manifest.toml``. The guard keeps
pytest (which may import this file without a package) from running the relative import.
"""

if __package__:
    from .addon import register, unregister  # noqa: F401
