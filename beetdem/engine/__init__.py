"""The DEM engine: Numba kernels (contact law, neighbour search, walls, time step)
and the plain-Python :class:`~beetdem.engine.simulation.Simulation` around them.

Kernels know nothing of experiments; see ARCHITECTURE.md for the order of one step.
"""
