"""beetdem — an open, verified Numba DEM toolkit for crop-particle calibration.

SI units inside (m, kg, s, rad, Pa); millimetres and degrees appear only at the
edges (CLI options, CSV columns named ``*_mm`` / ``*_deg``) where the paper uses them.
"""

__version__ = "0.1.0"
