"""The one Python time loop around the kernels.

A :class:`Simulation` owns the state arrays of a :class:`~beetdem.engine.scene.Scene`
and advances them; observers are called every n steps and a stop rule is
checked every ``check_every`` steps.  The order of one step (ARCHITECTURE.md):

1. first half kick of v and L (forces of the previous step), drift of x and q;
2. t += dt, wall poses from their prescribed motions;
3. element world positions; neighbour list rebuilt if any element moved more
   than half the skin since the last build;
4. element–element and element–wall contact forces (history updated);
5. per-body reduction of forces and torques (fixed order, plus gravity);
6. second half kick.
"""

from __future__ import annotations

import sys
import time as _time
import types
from dataclasses import dataclass

import numba
import numpy as np

from beetdem._jit import serial
from beetdem.engine import contacts as _c
from beetdem.engine import fdot
from beetdem.engine import integrate as _i
from beetdem.engine.contact_law import pair_parameter_table
from beetdem.engine.energy import contact_energies
from beetdem.engine.health import first_non_finite_body, first_nonzero, first_runaway_body
from beetdem.engine.stability import stable_time_step
from beetdem.engine.neighbours import build_pairs
from beetdem.engine.probe import N_TRACE
from beetdem.engine.scene import Scene
from beetdem.engine.step import NEEDS_CAPACITY, advance, compute_forces
from beetdem.engine.wall_arrays import pack_walls
from beetdem.engine.wall_candidates import (MAX_WALL_CANDIDATES, build_wall_candidates,
                                            wall_speed_bounds)
from beetdem.engine.wall_kernels import update_wall_pose
from beetdem.materials import rayleigh_time


RUNAWAY_SPEED = 1000.0
"""[m/s] A body faster than this stops the run (far beyond any granular flow: such a speed
comes from a numerical blow-up, e.g. an overlap deeper than an element's radius, and would
otherwise throw the body out of the scene unnoticed)."""

class UnstableStepError(RuntimeError):
    """The stability guard stopped a run: the stable step of some body's current contacts
    fell below ``MIN_STABILITY_RATIO`` of the time step (a smaller ``dt_fraction`` carries it)."""


MIN_STABILITY_RATIO = 0.67
"""The health check stops a run when the stable step of the current contacts
(:mod:`beetdem.engine.stability`) falls below this multiple of the time step.  The estimate
is conservative by a damping-dependent factor, so the limit is set from runs, not theory
(NOTES.md, "stability guard"): every run seen to diverge had come below 0.643 of it (a beet
sphere resting on steel at the largest step, e = 0.1; the 2500-beet unloading column, 0.586),
and runs came down to 0.69 (the same sphere, e = 0.5) and 0.736 (the 1400-beet column)
without diverging."""

PARALLEL_THRESHOLD = 1500
"""Scenes with fewer element spheres run on one thread by default."""


TWIN_BODY_LIMIT = 1500
"""One-thread scenes with fewer bodies than this run the kernels' serial twins."""


def step_kernels(threads: int, n_bodies: int) -> types.SimpleNamespace:
    """The kernels a :class:`Simulation` calls.  A one-thread scene of fewer than
    :data:`TWIN_BODY_LIMIT` bodies gets their serial twins (:func:`beetdem._jit.serial`: no
    parallel-region launch, bitwise the same results); any other scene the parallel
    kernels, also on one thread.  Measured (bench/README.md, session 5): a one-body drop
    step 7.9 → 2.4 µs with twins, a 200- or 250-clump repose step about 3 % faster, but the
    settled pile of 10,000 spheres slower — Numba compiles a parallel loop body with
    non-aliasing arrays, and the twins' per-body kick loops run 2–3× slower there."""
    pick = serial if threads == 1 and n_bodies < TWIN_BODY_LIMIT else (lambda k: k)
    return types.SimpleNamespace(advance=pick(advance), compute_forces=pick(compute_forces),
                                 kick=pick(_i.kick), element_positions=pick(_i.element_positions),
                                 build_pairs=pick(build_pairs),
                                 build_wall_candidates=pick(build_wall_candidates))


def _rotation_matrix(q: np.ndarray) -> np.ndarray:
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


@dataclass
class RunResult:
    reason: str          # "time" | "stopped"
    steps: int
    sim_time: float      # [s]
    wall_seconds: float


class Simulation:
    """Advance a scene in time.

    dt: time step [s]; default ``dt_fraction`` (0.2, EDEM's automatic choice) of
    the Rayleigh time of the smallest element sphere; a step above the Rayleigh
    time is refused.  skin: Verlet skin [m], default half the smallest element
    radius.  clip_normal: clip the total normal force at zero (off by default,
    as in EDEM and LIGGGHTS).  threads: Numba threads for this simulation's
    kernels; default 1 below :data:`PARALLEL_THRESHOLD` elements (a parallel
    region costs more than a small scene's whole step, badly so on a loaded
    machine) and all available threads above.  Results are bitwise identical
    for any thread count.
    """

    def __init__(self, scene: Scene, dt: float | None = None, dt_fraction: float = 0.2,
                 skin: float | None = None, clip_normal: bool = False,
                 threads: int | None = None):
        if not scene.bodies:
            raise ValueError("the scene has no bodies")
        mats = list(scene.materials.values())
        self.material_index = {m.name: k for k, m in enumerate(mats)}
        self.pair_table = pair_parameter_table(mats, scene.interactions)
        self.scene = scene
        self.gravity = np.asarray(scene.gravity, dtype=np.float64).reshape(3)
        self._pack_bodies(scene)
        self._check_interactions(scene)
        t_rayleigh = min(rayleigh_time(r, scene.materials[b.template.material])
                         for b in scene.bodies for r in b.template.radii)
        self.rayleigh_time = t_rayleigh
        if dt is None:
            if not (0 < dt_fraction <= 1):
                raise ValueError(f"dt_fraction must lie in (0, 1], got {dt_fraction}")
            dt = dt_fraction * t_rayleigh
        if not (np.isfinite(dt) and dt > 0):
            raise ValueError(f"time step must be > 0 s, got {dt}")
        if dt > t_rayleigh:
            raise ValueError(f"time step {dt:.3e} s exceeds the Rayleigh time {t_rayleigh:.3e} s "
                             "of the smallest element sphere")
        self.dt = float(dt)
        self.skin = float(0.5 * self.elem_radius.min() if skin is None else skin)
        if not self.skin > 0:
            raise ValueError(f"skin must be > 0 m, got {skin}")
        self.clip_normal = bool(clip_normal)
        n_elem = len(self.elem_radius)
        self.threads = int(threads) if threads is not None else (
            1 if n_elem < PARALLEL_THRESHOLD else numba.config.NUMBA_NUM_THREADS)
        if not 1 <= self.threads <= numba.config.NUMBA_NUM_THREADS:
            raise ValueError(f"threads must lie in 1..{numba.config.NUMBA_NUM_THREADS}, got {threads}")
        numba.set_num_threads(self.threads)
        self._k = step_kernels(self.threads, len(scene.bodies))
        self._no_trace = np.zeros((0, N_TRACE))
        self._pack_walls(scene)
        self._start()

    # ---- set-up -------------------------------------------------------------------------
    def _pack_bodies(self, scene: Scene) -> None:
        nb = len(scene.bodies)
        counts = np.array([b.template.n_elements for b in scene.bodies])
        self.body_elem_start = np.zeros(nb + 1, np.int64)
        self.body_elem_start[1:] = np.cumsum(counts)
        self.pos = np.array([b.position for b in scene.bodies])
        self.quat = np.array([b.orientation for b in scene.bodies])
        self.vel = np.array([b.velocity for b in scene.bodies])
        self.mass = np.array([b.template.mass for b in scene.bodies])
        self.inertia = np.array([b.template.inertia for b in scene.bodies])
        self.body_mat = np.array([self.material_index[b.template.material] for b in scene.bodies],
                                 np.int64)
        self.angmom = np.empty((nb, 3))
        for k, b in enumerate(scene.bodies):
            rot = _rotation_matrix(self.quat[k])
            self.angmom[k] = fdot.angular_momentum(rot, b.template.inertia, b.angular_velocity)
        self.elem_body = np.repeat(np.arange(nb, dtype=np.int64), counts)
        self.elem_offset = np.concatenate([b.template.offsets for b in scene.bodies])
        self.elem_radius = np.concatenate([b.template.radii for b in scene.bodies])
        ne = len(self.elem_radius)
        self.elem_pos = np.zeros((ne, 3))
        self.elem_pos_build = np.zeros((ne, 3))
        z3 = lambda n: np.zeros((n, 3))  # noqa: E731
        self.force, self.torque, self.omega = z3(nb), z3(nb), z3(nb)
        self.vel_pred, self.w_half, self.w_pred, self._omega_dir = z3(nb), z3(nb), z3(nb), z3(nb)
        self.roll = np.zeros(nb)
        for arr, what in ((self.pos, "position"), (self.vel, "velocity"), (self.angmom, "angular velocity")):
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"body {int(np.where(~np.isfinite(arr))[0][0])}: {what} is not finite")

    def _check_interactions(self, scene: Scene) -> None:
        used = set(self.body_mat.tolist())
        wall_mats = {self.material_index[w.material] for w in scene.walls}
        names = {v: k for k, v in self.material_index.items()}
        for a in used:
            for b in used | wall_mats:
                if np.isnan(self.pair_table[a, b, 0]):
                    raise ValueError(f"no interaction given for materials {names[a]!r}–{names[b]!r}")

    def _pack_walls(self, scene: Scene) -> None:
        w = pack_walls(scene.walls, self.material_index)
        self.walls = w
        self.wall_geom_cur = w.geometry.copy()
        self.wall_kin = np.zeros((len(w.kind), 9))
        self.tri_cur = w.tri_ref.copy()
        ne = len(self.elem_radius)
        S, C = _c.MAX_WALL_CONTACTS, _c.MAX_MESH_CANDIDATES
        self.slot_n = np.zeros(ne, np.int64)
        self.slot_key = np.full((ne, S), _c.EMPTY_KEY, np.int64)
        self.slot_wall = np.full((ne, S), -1, np.int64)
        self.slot_hist, self.slot_rhist = np.zeros((ne, S, 4)), np.zeros((ne, S, 3))
        self.slot_force, self.slot_torque, self.slot_cp = (np.zeros((ne, S, 3)) for _ in range(3))
        self.slot_roll, self.slot_delta, self.slot_energy = (np.zeros((ne, S)) for _ in range(3))
        nt = numba.config.NUMBA_NUM_THREADS   # wall_forces scratch: one row per thread
        self._cand_f, self._cand_i = np.zeros((nt, C, 7)), np.zeros((nt, C, 4), np.int64)
        self._new_f, self._new_i = np.zeros((nt, S, 22)), np.zeros((nt, S, 2), np.int64)
        self._overflow = np.zeros(ne, np.int64)
        self._wc_n = np.full(ne, -1, np.int64)      # wall candidates (wall_candidates.py)
        self._wc_wall = np.zeros((ne, MAX_WALL_CANDIDATES), np.int64)
        self._wc_tri = np.zeros((ne, MAX_WALL_CANDIDATES), np.int64)
        self._wc_tau = np.zeros(len(w.kind))
        self._wall_speed = wall_speed_bounds(w.kind, w.motion, w.tri_start, w.tri_ref)

    # ---- one step -----------------------------------------------------------------------
    def _tuples(self):
        B = (self.pos, self.quat, self.vel, self.angmom, self.force, self.torque, self.roll,
             self.mass, self.inertia, self.body_mat, self.body_elem_start, self.vel_pred,
             self.w_half, self.w_pred, self.omega, self._omega_dir)
        E = (self.elem_body, self.elem_offset, self.elem_radius, self.elem_pos, self.elem_pos_build)
        P = (self.row_start, self.pair_i, self.pair_j, self.pair_hist, self.pair_rhist,
             self.col_start, self.col_pair, self.pair_force, self.pair_torque, self.pair_cp,
             self.pair_roll, self.pair_delta)
        w = self.walls
        W = (w.kind, w.material, w.geometry, w.motion, w.tri_start, w.tri_ref, w.tri_vert,
             w.tri_edge, w.tri_key, w.edge_tris, w.edge_verts, w.edge_key, w.vert_key,
             w.vert_tri_start, w.vert_tris, self.wall_geom_cur, self.wall_kin, self.tri_cur)
        S = (self.slot_n, self.slot_key, self.slot_wall, self.slot_hist, self.slot_rhist,
             self.slot_force, self.slot_torque, self.slot_cp, self.slot_roll, self.slot_delta,
             self._cand_f, self._cand_i, self._new_f, self._new_i, self._overflow,
             self._wc_n, self._wc_wall, self._wc_tri, self._wc_tau, self._wall_speed)
        return B, E, P, W, S

    def _update_walls(self) -> None:
        w = self.walls
        update_wall_pose(self.time, w.kind, w.geometry, w.motion, w.tri_start, w.tri_ref,
                         self.wall_geom_cur, self.wall_kin, self.tri_cur)

    def _allocate_pairs(self, capacity: int) -> None:
        """(Re)allocate the pair arrays with room for ``capacity`` pairs, keeping the
        current list and its history."""
        old = None if not hasattr(self, "pair_j") else (self.pair_j, self.pair_hist, self.pair_rhist)
        cap = max(int(capacity), 16)
        self.pair_i, self.pair_j = np.zeros(cap, np.int64), np.zeros(cap, np.int64)
        self.col_pair = np.zeros(cap, np.int64)
        self.pair_hist, self.pair_rhist = np.zeros((cap, 4)), np.zeros((cap, 3))
        self.pair_force, self.pair_torque, self.pair_cp = (np.zeros((cap, 3)) for _ in range(3))
        self.pair_roll, self.pair_delta, self.pair_energy = np.zeros((cap, 2)), np.zeros(cap), np.zeros(cap)
        if old is not None:
            n = int(self._counters[1])
            self.pair_j[:n], self.pair_hist[:n], self.pair_rhist[:n] = old[0][:n], old[1][:n], old[2][:n]

    def _rebuild(self) -> None:
        while True:
            n = self._k.build_pairs(self.elem_pos, self.elem_radius, self.elem_body, self.skin,
                                    self.row_start, self.pair_i, self.pair_j, self.pair_hist,
                                    self.pair_rhist, self.col_start, self.col_pair)
            if n >= 0:
                break
            self._allocate_pairs(int(1.5 * -n))
        self._counters[1] = n
        self._counters[2] += 1
        self.elem_pos_build[:] = self.elem_pos
        self._build_wall_candidates()

    def _build_wall_candidates(self) -> None:
        w = self.walls
        self._k.build_wall_candidates(self.time, self.elem_pos_build, self.elem_radius, self.skin,
                                      w.kind, self.wall_geom_cur, w.motion, w.tri_start,
                                      self.tri_cur, self._wc_n, self._wc_wall, self._wc_tri,
                                      self._wc_tau, self._wall_speed)

    def set_wall_motion(self, wall: int, velocity=None, start: float | None = None,
                        stop: float | None = None) -> None:
        """Reschedule wall ``wall``'s prescribed motion during a run: its translation
        ``velocity`` [m/s] and its active interval ``start``–``stop`` [s, absolute time]
        (omitted fields keep their values; the angular velocity and pivot stay as built).
        The wall-speed bounds and the wall candidate lists are refreshed, so the lists stay
        complete (engine/wall_candidates.py)."""
        if not 0 <= wall < len(self.walls.kind):
            raise ValueError(f"wall must lie in 0..{len(self.walls.kind) - 1}, got {wall}")
        row = self.walls.motion[wall]
        new = row.copy()
        if velocity is not None:
            v = np.asarray(velocity, dtype=np.float64).reshape(3)
            if not np.all(np.isfinite(v)):
                raise ValueError(f"wall velocity must be finite, got {v}")
            new[0:3] = v
        if start is not None:
            new[9] = float(start)
        if stop is not None:
            new[10] = float(stop)
        if not new[10] >= new[9]:
            raise ValueError(f"motion stop ({new[10]} s) must not precede start ({new[9]} s)")
        row[:] = new
        w = self.walls
        self._wall_speed[:] = wall_speed_bounds(w.kind, w.motion, w.tri_start, w.tri_ref)
        self._build_wall_candidates()

    def _start(self) -> None:
        ne = len(self.elem_radius)
        self._clock = np.zeros(1)
        self._counters = np.zeros(4, np.int64)  # steps, n_pairs, rebuilds, pairs needed
        self.min_stability_ratio = np.inf   # smallest stable step / dt seen by a health check
        self.row_start = np.zeros(ne + 1, np.int64)
        self.col_start = np.zeros(ne + 1, np.int64)
        self._allocate_pairs(8 * ne)
        self._update_walls()
        self._k.element_positions(self.pos, self.quat, self.elem_body, self.elem_offset,
                                  self.elem_pos, self.elem_pos_build, 0.5 * self.skin)
        self._rebuild()
        B, E, P, W, S = self._tuples()
        self._k.compute_forces(0.0, self.gravity, self.clip_normal, self.pair_table,
                               self._counters[1], B, E, P, W, S)
        self._k.kick(0.0, self.vel, self.angmom, self.quat, self.force, self.torque, self.roll,
                     self.mass, self.inertia, self.omega, self._omega_dir)
        self.w_half[:] = self.omega

    @property
    def time(self) -> float:
        """Simulated time [s]."""
        return float(self._clock[0])

    @property
    def step_count(self) -> int:
        return int(self._counters[0])

    @property
    def rebuilds(self) -> int:
        return int(self._counters[2])

    @property
    def n_pairs(self) -> int:
        return int(self._counters[1])

    def advance(self, n_steps: int) -> None:
        """Advance by ``n_steps`` time steps."""
        numba.set_num_threads(self.threads)
        self._advance(n_steps)

    def trace(self, n_steps: int, body: int = 0) -> np.ndarray:
        """Advance by ``n_steps`` steps and return body ``body``'s state after each of them,
        recorded inside the jitted loop: an array (n_steps, len(TRACE_COLUMNS)), columns
        :data:`beetdem.engine.probe.TRACE_COLUMNS` (SI).  The state is checked as by
        :meth:`run` at the end."""
        if not 0 <= body < len(self.mass):
            raise ValueError(f"body must lie in 0..{len(self.mass) - 1}, got {body}")
        rows = np.zeros((max(int(n_steps), 0), N_TRACE))
        numba.set_num_threads(self.threads)
        self._advance(n_steps, body, rows)
        self._check_health()
        return rows

    def _advance(self, n_steps: int, trace_body: int = -1, trace: np.ndarray | None = None) -> None:
        """:meth:`advance` with the thread count already set (by :meth:`run`, once per run);
        ``trace_body`` >= 0 records that body into ``trace`` (:meth:`trace`)."""
        remaining, resume = int(n_steps), False
        rows = self._no_trace if trace is None else trace
        while remaining > 0:
            B, E, P, W, S = self._tuples()
            done, status = self._k.advance(remaining, resume, self.dt, self._clock,
                                           self.gravity, self.clip_normal, self.skin,
                                           self.pair_table, self._counters, B, E, P, W, S,
                                           trace_body, rows)
            if trace_body >= 0:
                rows = rows[done:]
            remaining -= done
            resume = False
            if status == NEEDS_CAPACITY:
                self._allocate_pairs(int(1.5 * self._counters[3]))
                self._rebuild()
                resume = True

    def step(self) -> None:
        """Advance by one time step dt."""
        self.advance(1)

    def _check_health(self) -> None:
        b = first_non_finite_body(self.pos, self.vel)
        if b >= 0:
            raise FloatingPointError(f"body {b} has a non-finite position or "
                                     f"velocity at t = {self.time:.6g} s (step {self.step_count})")
        b = first_runaway_body(self.vel, RUNAWAY_SPEED)
        if b >= 0:
            raise RuntimeError(f"body {b} moves at {float(np.linalg.norm(self.vel[b])):.4g} m/s "
                               f"(> {RUNAWAY_SPEED:g} m/s) at t = {self.time:.6g} s (step "
                               f"{self.step_count}): a numerical blow-up, e.g. an impact too fast "
                               "for the time step or an overlap deeper than an element radius")
        e = first_nonzero(self._overflow)
        if e >= 0:
            raise RuntimeError(f"element {e} touches more than {_c.MAX_WALL_CONTACTS} wall features")
        dt_stable, b = self.stable_time_step()
        self.min_stability_ratio = min(self.min_stability_ratio, dt_stable / self.dt)
        if dt_stable < MIN_STABILITY_RATIO * self.dt:
            raise UnstableStepError(
                f"the stable step of body {b}'s current contacts, {dt_stable:.4g} s, is below "
                f"{MIN_STABILITY_RATIO:g} of the time step {self.dt:.4g} s at t = {self.time:.6g} s "
                f"(step {self.step_count}; beetdem.engine.stability): the contacts are too stiff "
                "or too damped for this step, as under a heavy load, and the run would blow up; "
                "use a smaller dt_fraction or a lighter load")

    def stable_time_step(self) -> tuple[float, int]:
        """(dt_stable [s], body): the largest step the explicit integration takes stably
        with the current contacts' stiffness and damping, per body, and the body that
        sets it (:mod:`beetdem.engine.stability`; inf and −1 without contacts)."""
        dt_stable, b = stable_time_step(
            self.n_pairs, self.pair_i, self.pair_j, self.pair_delta, self.pair_cp, self.elem_pos,
            self.elem_radius, self.elem_body, self.pos, self.mass, self.inertia, self.body_mat,
            self.pair_table, self.slot_n, self.slot_wall, self.slot_delta, self.slot_cp,
            self.walls.material)
        return float(dt_stable), int(b)

    def run(self, duration: float | None = None, *, stop=None, check_every: int = 50,
            observers=(), max_duration: float | None = None, progress: bool = False) -> RunResult:
        """Run for ``duration`` [s], or until ``stop(sim)`` is true (checked every
        ``check_every`` steps) but at most ``max_duration`` [s].  Each observer is a
        callable with an ``every`` attribute (steps), called as ``observer(sim)``."""
        limit = duration if duration is not None else max_duration
        if limit is None:
            raise ValueError("give a duration or a stop rule with max_duration")
        if not (limit >= 0):
            raise ValueError(f"duration must be >= 0 s, got {limit}")
        n_steps = int(round(limit / self.dt))
        start = _time.perf_counter()
        last_print = start
        everies = [int(o.every) for o in observers] + [int(check_every)]
        if min(everies) < 1:
            raise ValueError("observer and check intervals must be >= 1 step")
        done = 0
        numba.set_num_threads(self.threads)
        while done < n_steps:
            s0 = self.step_count
            chunk = min(n_steps - done, min(e - s0 % e for e in everies))
            self._advance(chunk)
            done += chunk
            for obs in observers:
                if self.step_count % obs.every == 0:
                    obs(self)
            if self.step_count % check_every == 0 or done == n_steps:
                self._check_health()
                if stop is not None and stop(self):
                    return RunResult("stopped", done, self.time, _time.perf_counter() - start)
                if progress and _time.perf_counter() - last_print > 5.0:
                    last_print = _time.perf_counter()
                    print(f"  t = {self.time:.3f} s, step {self.step_count}, "
                          f"KE = {self.kinetic_energy():.3e} J", file=sys.stderr)
        return RunResult("time", done, self.time, _time.perf_counter() - start)

    # ---- observables (SI) ---------------------------------------------------------------
    def kinetic_energy(self) -> float:
        """Translational plus rotational kinetic energy [J]."""
        return float(0.5 * np.sum(self.mass * np.sum(self.vel**2, axis=1))
                     + 0.5 * np.sum(self.angmom * self.omega))

    def potential_energy(self) -> float:
        """Gravitational potential energy −Σ m g·x [J]."""
        return float(-np.sum(self.mass * (self.pos @ self.gravity)))

    def elastic_energy(self) -> float:
        """Energy stored in the normal and tangential springs of all contacts [J], computed
        from the contacts' overlaps and histories (:mod:`beetdem.engine.energy`)."""
        contact_energies(self.n_pairs, self.pair_i, self.pair_j, self.elem_radius,
                         self.elem_body, self.body_mat, self.walls.material, self.pair_table,
                         self.pair_delta, self.pair_hist, self.slot_n, self.slot_wall,
                         self.slot_delta, self.slot_hist, self.pair_energy, self.slot_energy)
        occupied = np.arange(self.slot_key.shape[1])[None, :] < self.slot_n[:, None]
        return float(self.pair_energy[:self.n_pairs].sum() + self.slot_energy[occupied].sum())

    def contact_count(self) -> tuple[int, int]:
        """(element–element contacts with overlap, element–wall contacts)."""
        return int(np.count_nonzero(self.pair_delta[:self.n_pairs] > 0)), int(self.slot_n.sum())

    def wall_force(self, wall: int) -> np.ndarray:
        """Total contact force exerted by the elements on wall ``wall`` [N]."""
        occupied = np.arange(self.slot_key.shape[1])[None, :] < self.slot_n[:, None]
        mask = occupied & (self.slot_wall == wall)
        return -self.slot_force[mask].sum(axis=0)

    def element_positions(self) -> np.ndarray:
        return self.elem_pos.copy()

    def contact_report(self) -> dict:
        """Per-contact arrays for tests: pairs (i, j, overlap, force on i, contact point)
        and wall contacts (element, wall, overlap, force on element, contact point)."""
        n = self.n_pairs
        live = np.zeros(len(self.pair_delta), bool)
        live[:n] = self.pair_delta[:n] > 0
        occupied = np.arange(self.slot_key.shape[1])[None, :] < self.slot_n[:, None]
        elem, slot = np.nonzero(occupied)
        return {
            "pair_i": self.pair_i[live], "pair_j": self.pair_j[live],
            "pair_overlap": self.pair_delta[live], "pair_force": self.pair_force[live],
            "pair_point": self.pair_cp[live], "pair_history": self.pair_hist[live, :3],
            "wall_element": elem, "wall_index": self.slot_wall[elem, slot],
            "wall_overlap": self.slot_delta[elem, slot], "wall_force": self.slot_force[elem, slot],
            "wall_point": self.slot_cp[elem, slot], "wall_history": self.slot_hist[elem, slot, :3],
        }
