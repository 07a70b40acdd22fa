"""Reading Blender: the scene gathered into the pure state, mesh attribute names, settings."""
