"""Writers: snapshots of a running simulation for visualisation (:mod:`beetdem.output.vtk`)."""

from beetdem.output.vtk import VtkWriter, read_vtp, write_vtp

__all__ = ["VtkWriter", "read_vtp", "write_vtp"]
