"""What the user touches: properties, preferences, operators, panels, menus, presets."""
