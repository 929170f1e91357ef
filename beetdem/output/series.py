"""Time series of chosen quantities of a running simulation, as a table.

:class:`TimeSeries` is an observer (``every`` steps, called as ``series(sim)``) that records
one row per call: the time [s], the step, and each quantity asked for by name.  Built-in
names (:data:`QUANTITIES`, SI units):

=====================  ===============================================================
``kinetic_energy``     translational plus rotational kinetic energy [J]
``potential_energy``   gravitational potential energy −Σ m g·x [J]
``elastic_energy``     energy in the contacts' normal and tangential springs [J]
``pair_contacts``      element–element contacts with overlap
``wall_contacts``      element–wall contacts
``max_speed``          largest body speed [m/s]
=====================  ===============================================================

and any other ``name=callable(sim)`` given as a keyword, e.g. ``wall_force(w)`` (the force
the elements exert on wall ``w`` [N], three columns ``<name>_x``, ``_y``, ``_z``) or
``body_position(b)`` [m].  A quantity returning a 3-vector gives three columns.  Recording
reads the simulation and changes nothing in it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

__all__ = ["TimeSeries", "QUANTITIES", "wall_force", "body_position", "body_velocity"]


def _max_speed(sim) -> float:
    return float(np.sqrt((sim.vel**2).sum(axis=1)).max()) if len(sim.vel) else 0.0


QUANTITIES = {
    "kinetic_energy": lambda sim: sim.kinetic_energy(),
    "potential_energy": lambda sim: sim.potential_energy(),
    "elastic_energy": lambda sim: sim.elastic_energy(),
    "pair_contacts": lambda sim: sim.contact_count()[0],
    "wall_contacts": lambda sim: sim.contact_count()[1],
    "max_speed": _max_speed,
}
"""The built-in quantities by name (module docstring)."""


def wall_force(wall: int):
    """Quantity: the total contact force of the elements on wall ``wall`` [N] (3 columns)."""
    return lambda sim: sim.wall_force(wall)


def body_position(body: int):
    """Quantity: the centre of mass of body ``body`` [m] (3 columns)."""
    return lambda sim: sim.pos[body].copy()


def body_velocity(body: int):
    """Quantity: the velocity of body ``body`` [m/s] (3 columns)."""
    return lambda sim: sim.vel[body].copy()


class TimeSeries:
    """Observer recording ``names`` (built-in, :data:`QUANTITIES`) and the ``named``
    callables every ``every`` steps; :meth:`frame` gives the table, :meth:`write_csv` writes
    it.  Example: ``TimeSeries(100, "kinetic_energy", "pair_contacts", floor=wall_force(0))``."""

    def __init__(self, every: int = 100, *names: str, **named):
        if int(every) < 1:
            raise ValueError(f"time-series interval must be >= 1 step, got {every}")
        unknown = [n for n in names if n not in QUANTITIES]
        if unknown:
            raise ValueError(f"unknown quantities {unknown}; built-in: {sorted(QUANTITIES)} "
                             "(or pass name=callable(sim))")
        clash = sorted(set(names) & set(named)) + sorted({"time", "step"} & (set(names) | set(named)))
        if clash:
            raise ValueError(f"quantity names given twice or reserved: {clash}")
        for name, fn in named.items():
            if not callable(fn):
                raise TypeError(f"quantity {name!r} must be callable(sim), got {type(fn).__name__}")
        self.every = int(every)
        self._quantities = {**{n: QUANTITIES[n] for n in names}, **named}
        self._rows: list[dict] = []

    def __call__(self, sim) -> None:
        row = {"time": sim.time, "step": sim.step_count}
        for name, fn in self._quantities.items():
            value = np.asarray(fn(sim), dtype=float)
            if not np.all(np.isfinite(value)):
                raise FloatingPointError(f"quantity {name!r} is not finite at t = {sim.time:.6g} s")
            if value.shape == ():
                row[name] = float(value)
            elif value.shape == (3,):
                row.update({f"{name}_{c}": float(v) for c, v in zip("xyz", value)})
            else:
                raise ValueError(f"quantity {name!r} gave shape {value.shape}; need a number or a 3-vector")
        self._rows.append(row)

    def write(self, sim) -> None:
        """Record ``sim``'s current state now (skipped if this step is already recorded), so
        that an experiment's initial and final states are in the table too."""
        if not self._rows or self._rows[-1]["step"] != sim.step_count:
            self(sim)

    def frame(self) -> pd.DataFrame:
        """One row per record: ``time`` [s], ``step``, then the quantities' columns."""
        return pd.DataFrame(self._rows)

    def write_csv(self, path) -> Path:
        """Write :meth:`frame` as CSV (floats with 17 significant digits; ``pandas.read_csv``
        of pandas 3 reads back the same numbers, tested)."""
        path = Path(path)
        self.frame().to_csv(path, index=False)
        return path
