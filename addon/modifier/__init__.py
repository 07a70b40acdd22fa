"""The Geometry Nodes side: the Classic Shading modifier, its tree, the instances it lights."""
