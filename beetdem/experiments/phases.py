"""Declared phases of an experiment and their stop rules, as data.

A phase runs the simulation for at least ``min_duration`` and at most
``max_duration`` [s]; a settle phase stops earlier than its maximum as soon as
the mean kinetic energy per body falls below ``ke_per_body`` [J] (checked every
``check_every`` steps).  A phase with ``ke_per_body = None`` runs its maximum.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

from beetdem.engine.simulation import Simulation


@dataclass(frozen=True)
class Phase:
    """One phase: name, duration window [s] and kinetic-energy stop rule [J per body]."""

    name: str
    min_duration: float
    max_duration: float
    ke_per_body: float | None = None
    check_every: int = 50
    rule: str = ""
    """Plain-language stop rule of a phase that stops on something other than energy."""

    def __post_init__(self) -> None:
        if not (0.0 <= self.min_duration <= self.max_duration):
            raise ValueError(f"phase {self.name!r}: need 0 <= min_duration <= max_duration, got "
                             f"{self.min_duration}, {self.max_duration} s")
        if self.ke_per_body is not None and not self.ke_per_body > 0:
            raise ValueError(f"phase {self.name!r}: ke_per_body must be > 0 J, got {self.ke_per_body}")


@dataclass(frozen=True)
class PhaseRecord:
    """What a phase did: stop reason ("rule" or "max"), simulated time and steps, wall
    seconds, and the mean kinetic energy per body at its end [J]."""

    name: str
    reason: str
    sim_time: float
    steps: int
    wall_seconds: float
    ke_per_body_end: float

    def as_dict(self) -> dict:
        return asdict(self)


def run_phase(sim: Simulation, phase: Phase, stop=None, observers=()) -> PhaseRecord:
    """Run ``phase`` on ``sim`` (min duration first, then the stop rule up to the maximum).

    ``stop(sim) -> bool`` is the phase's own rule when it is not the energy rule
    (``phase.rule`` says what it is).  ``observers`` (read-only, e.g. a
    :class:`beetdem.output.VtkWriter`) are passed to every :meth:`Simulation.run` of the
    phase; they do not change the run."""
    n = len(sim.pos)
    t0, steps0 = sim.time, sim.step_count
    wall = 0.0
    reason = "max"
    if phase.min_duration > 0:
        wall += sim.run(phase.min_duration, check_every=phase.check_every, observers=observers).wall_seconds
    rest = phase.max_duration - (sim.time - t0)
    if rest > 0.5 * sim.dt:
        if phase.ke_per_body is None and stop is None:
            wall += sim.run(rest, check_every=phase.check_every, observers=observers).wall_seconds
        else:
            if stop is None:
                limit = phase.ke_per_body * n
                stop = lambda s: s.kinetic_energy() < limit  # noqa: E731
            res = sim.run(stop=stop, max_duration=rest, check_every=phase.check_every,
                          observers=observers)
            wall += res.wall_seconds
            reason = "rule" if res.reason == "stopped" else "max"
    elif phase.ke_per_body is not None and sim.kinetic_energy() < phase.ke_per_body * n:
        reason = "rule"
    return PhaseRecord(phase.name, reason, sim.time - t0, sim.step_count - steps0, wall,
                       sim.kinetic_energy() / n)


def snapshot(sim: Simulation, observers=()) -> None:
    """Give every observer that has a ``write(sim)`` method (a writer of snapshots) the
    current state: an experiment calls it on its initial and its final state, which the
    observers' ``every`` may miss."""
    for obs in observers:
        write = getattr(obs, "write", None)
        if callable(write):
            write(sim)
