"""Rasterization: clipping, coverage with the fill rule, depth, interpolation."""
