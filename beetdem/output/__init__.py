"""Writers and recorders: observers that take what a running simulation shows —
snapshots for visualisation (:mod:`beetdem.output.vtk`) and time series of chosen quantities
(:mod:`beetdem.output.series`)."""

from beetdem.output.series import QUANTITIES, TimeSeries, body_position, body_velocity, wall_force
from beetdem.output.vtk import VtkWriter, read_vtp, write_vtp

__all__ = ["QUANTITIES", "TimeSeries", "VtkWriter", "body_position", "body_velocity", "read_vtp",
           "wall_force", "write_vtp"]
