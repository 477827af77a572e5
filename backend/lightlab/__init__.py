"""Lighting Lab: the OpenGL 1.x fixed-function lighting model, for learning it.

The pipeline runs one way through modules named after its stages:
scene (validated input) -> meshes -> transforms -> lighting -> raster (clipping, coverage,
depth, interpolation) -> image, with `renderers` putting the stages together.
"""

__version__ = "0.1.0"
