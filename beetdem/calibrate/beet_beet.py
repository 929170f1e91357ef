"""The paper's beet–beet calibration (section 3.4) from beetdem's own simulations.

1. Steepest ascent (Table 5): the paper's seven groups a–g of beet–beet
   (e, μs, μr), each simulated by a cylinder-lifting run; relative error
   (Eq. 5) against the measured 31.41°.  Until the simulated angles bracket
   31.41° and the smallest error is not at an end (:func:`extension_side`), the
   path is extended by the same step, two groups at a time (``a-1``, ``a-2`` …
   below a and ``g+1``, ``g+2`` … above g).
2. Levels (Table 6): the best group is coded 0, its neighbours −1 and +1
   (:func:`beetdem.stats.levels_from_path`); axial points at ±1.682.
3. Rotatable CCD (Table 7): 23 runs, 9 centre points; every run has its own
   packing seed, so the centre replicates differ by packing only.
   Replication: every run of Tables 5 and 7 is the mean angle of
   :data:`PILES_PER_POINT` piles (full fidelity 3, quick 1), pile j seeded
   seed + j·:data:`SEED_STRIDE`; the model is fitted to the run means, and
   the pure error is the spread of the nine centre means.
4. Eq. 9 and Table 8: full quadratic model of the relative error Y on the coded
   factors, Design-Expert ANOVA (type III) with lack of fit against pure error.
5. Eq. 10: the constrained minimum of Y inside the ±1.682 box, and
   :data:`VERIFY_RUNS` verification runs there (new seeds; the paper ran three),
   which keep their final piles (:class:`PileRun`; the first is the pile figure).
6. The angle surface: the same quadratic fitted to the simulated angle θ
   (smooth where |θ − 31.41| has a V), the set of coded points where it
   predicts 31.41° (the paper's "multiple feasible parameter combinations"), and
   the point of that set nearest the design centre — the one beetdem
   recommends (lowest prediction variance of a rotatable design, least
   extrapolation) — with the same verification runs.
7. Unloading validation (section 3.4.6): three unloading runs with the Eq. 10
   parameters, and three with the recommended set, against 31.76°; nothing is
   tuned to it.

Every simulation goes through :func:`beetdem.calibrate.runner.run_many` with a
resumable store; the store directory is per code version (:func:`code_version`).
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, replace
from functools import partial
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import optimize

import beetdem
from beetdem.calibrate.runner import run_many
from beetdem.engine.simulation import UnstableStepError
from beetdem.calibrate.source_version import update_with_sources
from beetdem.experiments.repose import (ReposeParams, flank_window, repose_params, run_repose,
                                        with_beet_beet)
from beetdem.experiments.unloading import UnloadingParams, run_unloading, unloading_params
from beetdem.geometry import representative_beet_template
from beetdem.materials import BEET_STEEL, Interaction
from beetdem.reference import load_paper_table, quantities
from beetdem.stats import (anova, central_composite, constrained_minima, fit_quadratic_surface,
                           levels_from_path, relative_error_pct, rotatable_alpha)

FACTORS = ("restitution", "static_friction", "rolling_friction")
CODED = ("A", "B", "C")
N_CENTRE = 9
MAX_EXTENSIONS = 4
"""Rounds of path extension before giving up."""
EXTEND_BATCH = 2
"""Groups added per round (the best group at an end means at least one more is needed)."""
SEEDS = dict(path=100, ccd=1000, optimum=2000, recommended=2500, unloading=3000)
"""First packing seed of each family of runs (run k uses first + k)."""
PILES_PER_POINT = dict(quick=1, full=3, large=1)
"""Piles averaged into one run of Tables 5 and 7, by fidelity.  One pile per design point
made the full-fidelity tables a draw of the packing noise (the same pipeline, run twice
with marginally different beet–steel input, chose different best groups, and its CCD
model went from p = 0.008 to p = 0.75; NOTES.md, "Beet–beet experiments").  One
1000-beet pile (large) spreads 1.19° against the 4.58° of a 250-beet one, so one large
pile has about a fifth of the variance of a mean of three full piles (session-11 spread
study, NOTES.md)."""
VERIFY_RUNS = dict(quick=3, full=6, large=3)
"""Verification runs (one pile each) at the Eq. 10 optimum and at the recommended point:
the paper's three, and at full fidelity three more to halve the standard error's
variance (large: the paper's three, each a 1000-beet pile); the validation table reports
the mean of all and of the first three."""
SEED_STRIDE = 10_000
"""Pile j of a run uses the run's seed + j·SEED_STRIDE (pile 0 keeps the run's seed)."""


def fidelity_text(fidelity: str, ccd_piles: int | None = None) -> str:
    """One line saying what a fidelity means for the beet–beet runs (for reports);
    ``ccd_piles``: the piles per CCD run when a set overrode the fidelity's
    (:func:`calibrate_beet_beet`)."""
    p = repose_params(fidelity)
    caveat = ("; a quick pile read 2.4° ± 1.0° below a full one in the 15–85 % window and "
              "3.0° ± 1.9° below it in the window in root diameters (beetdem's session-9 CCD centre, "
              "NOTES.md): a preview, not full results" if fidelity == "quick" else
              "; the full pile scaled up fourfold (NOTES.md, \"Large fidelity\"): a run costs about 2.7x "
              "a full run (three 250-beet piles), its variance about a fifth" if fidelity == "large" else "")
    return (f"{fidelity}: {p.n_beets} beets per pile in a {p.cylinder_radius:.3g} m cylinder, lifted at "
            f"{p.lift_speed * 1e3:g} mm/s; {_piles_text(fidelity, ccd_piles)}; "
            f"{VERIFY_RUNS[fidelity]} verification runs{caveat}")


def _piles_text(fidelity: str, ccd_piles: int | None) -> str:
    piles = PILES_PER_POINT[fidelity]
    if ccd_piles is None or ccd_piles == piles:
        return f"{piles} pile(s) per run of Tables 5 and 7"
    return f"{piles} pile(s) per run of Table 5, {ccd_piles} per run of Table 7 (--ccd-piles)"


def measured_angles() -> tuple[float, float]:
    """(bench cylinder-lifting 31.41°, field unloading 31.76°) from reference/paper."""
    q = quantities("measured_bench")
    return float(q["repose_angle_bench_deg"]), float(q["repose_angle_unloading_field_deg"])


def code_version() -> str:
    """Short SHA-256 of the sources a run depends on, as code
    (:mod:`beetdem.calibrate.source_version`: comments and docstrings do not count), and of the
    beet template's numbers (the store's folder name: a code or geometry change never reuses
    stale runs)."""
    root = Path(beetdem.__file__).resolve().parent
    files = sorted([*root.glob("engine/*.py"), root / "materials.py", root / "bodies.py"])
    files += [root / "experiments" / f for f in ("repose.py", "unloading.py", "packing.py", "phases.py",
                                                 "common.py")]
    files += [root / "measure" / f for f in ("repose.py", "silhouette.py", "profile.py")]
    files += [root / "geometry" / "clearance.py"]
    h = hashlib.sha256()
    update_with_sources(h, files)
    t = representative_beet_template()  # the numbers a run uses, not the sidecar's metadata
    for a in (t.offsets, t.radii, np.array([t.mass]), t.inertia):
        h.update(np.ascontiguousarray(a, dtype=np.float64).tobytes())
    h.update(t.material.encode())
    return h.hexdigest()[:12]


@dataclass(frozen=True)
class AngleRun:
    """Stored outcome of one pile run (plain values): angle (mean ± std over the flanks
    of all views), the flank angles, wall seconds and the phases as (name, reason,
    simulated s, steps, wall s, final KE per beet J) tuples."""

    angle_deg: float
    std_deg: float
    flank_angles_deg: tuple
    wall_seconds: float
    phases: tuple
    retained_beets: int = 0
    dt_fraction: float = 0.0
    """The time step the run was made with, as a fraction of the Rayleigh time (0: not
    recorded); smaller than asked when :func:`with_step_fallback` re-ran it."""


@dataclass(frozen=True)
class PileRun(AngleRun):
    """:class:`AngleRun` plus the pile itself: the final element spheres as a flat tuple
    (x, y, z, r per element [m]).  Kept for the verification runs (a few hundred kB of
    JSON each in the run store), so that the pile figure of ``beetdem reproduce`` is
    drawn from a stored run instead of a re-simulated one."""

    elements: tuple = ()
    azimuths: int = 8
    toe_height: float = 0.0
    """[m] the stable region's lowest level above the floor the run measured with."""
    apex_depth: float = 0.0
    """[m] the stable region's depth below the apex the run measured with."""

    def spheres(self) -> tuple[np.ndarray, np.ndarray]:
        """(centres (n, 3) [m], radii (n,) [m]) of the final element spheres."""
        a = np.asarray(self.elements, dtype=np.float64).reshape(-1, 4)
        return a[:, :3].copy(), a[:, 3].copy()


@dataclass(frozen=True)
class PointResult:
    """The piles of one run of Table 5 or 7: mean angle over the piles [deg], the mean of
    the piles' flank spreads [deg], the spread between piles [deg] (NaN for one pile) and
    the piles themselves."""

    angle_deg: float
    std_deg: float
    pile_sd_deg: float
    retained_beets: float
    piles: tuple

    @classmethod
    def of(cls, piles) -> "PointResult":
        a = np.array([p.angle_deg for p in piles])
        return cls(float(a.mean()), float(np.mean([p.std_deg for p in piles])),
                   float(a.std(ddof=1)) if a.size > 1 else float("nan"),
                   float(np.mean([p.retained_beets for p in piles])), tuple(piles))


def pile_seeds(seed: int, piles: int) -> list[int]:
    """Packing seeds of the ``piles`` piles of a run whose seed is ``seed``."""
    if piles < 1:
        raise ValueError(f"a run needs at least one pile, got {piles}")
    return [int(seed) + j * SEED_STRIDE for j in range(piles)]


def run_points(base, xs, seeds, piles: int, run, label) -> list[PointResult]:
    """One :class:`PointResult` per natural point ``xs[k]`` (e, μs, μr), from ``piles``
    piles seeded :func:`pile_seeds` (``seeds[k]``); all piles go to ``run`` at once."""
    plist = [_param(base, x, sd) for x, s0 in zip(xs, seeds) for sd in pile_seeds(s0, piles)]
    res = run(plist, label)
    return [PointResult.of(res[k * piles:(k + 1) * piles]) for k in range(len(xs))]


def _pile_columns(table, points, seeds, piles):
    table["piles"] = piles
    table["seeds"] = [";".join(str(sd) for sd in pile_seeds(s0, piles)) for s0 in seeds]
    table["pile_angles_deg"] = [";".join(f"{p.angle_deg:.4f}" for p in pt.piles) for pt in points]
    table["pile_sd_deg"] = [pt.pile_sd_deg for pt in points]
    table["pile_dt_fractions"] = [";".join(f"{p.dt_fraction:g}" for p in pt.piles) for pt in points]


STEP_FALLBACK = 0.5
"""A pile run stopped by the stability guard is re-run once at this multiple of its
``dt_fraction`` (:func:`with_step_fallback`)."""


def with_step_fallback(fn, params):
    """(``fn(params)``, params used): if the engine's stability guard stops the run
    (:class:`~beetdem.engine.simulation.UnstableStepError`: the explicit step cannot carry
    its contacts, e.g. the fill of beets of low restitution), the same run once more at
    ``STEP_FALLBACK`` times the time step.  A run is never dropped from a design for it;
    the step used is recorded (``AngleRun.dt_fraction``).  A second stop is raised."""
    try:
        return fn(params), params
    except UnstableStepError:
        smaller = replace(params, dt_fraction=params.dt_fraction * STEP_FALLBACK)
        return fn(smaller), smaller


def _angle_run(result, params) -> AngleRun:
    return AngleRun(result.angle_deg, result.std_deg, tuple(result.flank_angles_deg),
                    result.wall_seconds,
                    tuple((p.name, p.reason, p.sim_time, p.steps, p.wall_seconds, p.ke_per_body_end)
                          for p in result.phases), result.retained_beets,
                    float(params.dt_fraction))


def repose_run(params: ReposeParams, threads: int = 1) -> AngleRun:
    """One cylinder-lifting run (module level, so a process pool can pickle it; ``threads``
    as in :func:`beetdem.experiments.repose.run_repose`: the same result on any number)."""
    return _angle_run(*with_step_fallback(partial(run_repose, threads=threads), params))


def repose_pile_run(params: ReposeParams) -> PileRun:
    """One cylinder-lifting run that keeps its final pile (:class:`PileRun`)."""
    res, used = with_step_fallback(run_repose, params)
    a = _angle_run(res, used)
    spheres = np.column_stack([res.element_positions, res.element_radii]).ravel()
    toe, apex = flank_window(params)
    return PileRun(a.angle_deg, a.std_deg, a.flank_angles_deg, a.wall_seconds, a.phases,
                   a.retained_beets, a.dt_fraction, tuple(float(v) for v in spheres),
                   int(params.azimuths), float(toe), float(apex))


def unloading_run(params: UnloadingParams, threads: int = 1) -> AngleRun:
    """One unloading run (``threads`` as in :func:`repose_run`)."""
    return _angle_run(*with_step_fallback(partial(run_unloading, threads=threads), params))


def observed_run(params: ReposeParams | UnloadingParams, make_observers, threads: int = 1) -> AngleRun:
    """One cylinder-lifting (:class:`ReposeParams`) or unloading run in this process, watched
    by the observers ``make_observers()`` returns (e.g. a :class:`beetdem.output.VtkWriter`).
    It is called afresh for each attempt, so that a run repeated at the smaller step
    (:func:`with_step_fallback`) is watched by new observers.  The result is that of
    :func:`repose_run` / :func:`unloading_run`: observers do not change a run."""
    run = run_repose if isinstance(params, ReposeParams) else run_unloading
    return _angle_run(*with_step_fallback(
        lambda p: run(p, observers=tuple(make_observers()), threads=threads), params))


def paper_path() -> pd.DataFrame:
    """Groups a–g of Table 5 (group, e, μs, μr) as transcribed."""
    t = load_paper_table("table5_steepest_ascent", ("group",) + FACTORS)
    return t[["group", *FACTORS]].reset_index(drop=True)


def extend_path(path: pd.DataFrame, side: str) -> pd.DataFrame:
    """Add one group at the ``"low"`` or ``"high"`` end, one path step further."""
    x = path[list(FACTORS)].to_numpy(float)
    if side == "high":
        new = x[-1] + (x[-1] - x[-2])
        if new[0] > 1.0:
            raise ValueError(f"extending the path above group {path.group.iloc[-1]} gives a "
                             f"restitution {new[0]:.3f} > 1")
        last = path.group.iloc[-1]
        label = "g+1" if last == "g" else f"g+{int(last[2:]) + 1}"
        row = pd.DataFrame([[label, *np.round(new, 6)]], columns=path.columns)
        return pd.concat([path, row], ignore_index=True)
    new = x[0] - (x[1] - x[0])
    if np.any(new <= 0):
        raise ValueError(f"extending the path below group {path.group.iloc[0]} gives non-positive "
                         f"parameters {new}")
    label = "a-1" if path.group.iloc[0] == "a" else f"a-{int(path.group.iloc[0][2:]) + 1}"
    row = pd.DataFrame([[label, *np.round(new, 6)]], columns=path.columns)
    return pd.concat([row, path], ignore_index=True)


def _param(base, values, seed):
    return with_beet_beet(base, *values, seed=seed)


def steepest_ascent(base: ReposeParams, run, measured: float, piles: int = 1):
    """Simulate the path (extending it if needed); returns (table5 frame, FactorLevels).

    ``run(list_of_params, label) -> list[AngleRun]``; each group's angle is the mean of
    ``piles`` piles (:func:`run_points`)."""
    path = paper_path()
    results: dict[str, PointResult] = {}
    stopped = ""
    for _ in range(MAX_EXTENSIONS + 1):
        todo = [g for g in path.group if g not in results]
        xs = [path.loc[path.group == g, list(FACTORS)].to_numpy(float)[0] for g in todo]
        seeds = [SEEDS["path"] + _group_index(g) for g in todo]
        for g, r in zip(todo, run_points(base, xs, seeds, piles, run, "table 5 (steepest ascent)")):
            results[g] = r
        angles = np.array([results[g].angle_deg for g in path.group])
        err = relative_error_pct(angles, measured)
        best = int(np.argmin(err))
        side = extension_side(angles, measured, best)
        if side is None:
            break
        try:
            for _ in range(EXTEND_BATCH):  # two groups at a time: both cores busy
                path = extend_path(path, side)
        except ValueError as exc:  # e would leave (0, 1]: the path cannot go further
            stopped = str(exc)
            break
    else:
        stopped = f"not bracketed after {MAX_EXTENSIONS} rounds of extension"
    path = path[path.group.isin(list(results))].reset_index(drop=True)
    angles = np.array([results[g].angle_deg for g in path.group])
    err = relative_error_pct(angles, measured)
    table = path.copy()
    table["simulated_angle_deg"] = [results[g].angle_deg for g in path.group]
    table["simulated_std_deg"] = [results[g].std_deg for g in path.group]
    table["retained_beets"] = [results[g].retained_beets for g in path.group]
    table["measured_angle_deg"] = measured
    table["relative_error_pct"] = err
    table["seed"] = [SEEDS["path"] + _group_index(g) for g in path.group]
    _pile_columns(table, [results[g] for g in path.group], table["seed"], piles)
    table["extension"] = [g not in "abcdefg" for g in path.group]
    table["bracketed"] = bool(angles.min() < measured < angles.max())
    table["stop_reason"] = stopped
    # the centre must have a neighbour on each side: if the smallest error is at an end of
    # a path that could not grow further, the best interior group is the centre (stated)
    # and the CCD around it must stay physical: 0 < e <= 1, mu > 0 at -/+1.682 (one step = its
    # difference to the next group)
    x = table[list(FACTORS)].to_numpy(float)
    step = np.gradient(x, axis=0)
    a = rotatable_alpha(3)
    feasible = np.all(x - a * np.abs(step) > 0, axis=1) & (x[:, 0] + a * np.abs(step[:, 0]) <= 1.0)
    feasible[[0, -1]] = False
    if not feasible.any():
        raise ValueError("no group of the steepest-ascent path can be the centre of a physical CCD")
    inner = err.copy()
    inner[~feasible] = err.max() + 1e3  # never the centre
    table["chosen_as_centre"] = np.arange(len(table)) == int(np.argmin(inner))
    levels = levels_from_path(table[list(FACTORS)].to_numpy(float), inner, FACTORS, symmetry_tol=1e-6)
    return table, levels


def extension_side(angles, measured: float, best: int):
    """Where the path must grow: ``None`` when it brackets ``measured`` (some simulated
    angle on each side of it) and its smallest error is not at an end; else ``"high"``
    or ``"low"`` — towards the measured value along the path's trend (least-squares
    slope of angle against group index) when it does not bracket it, towards the end
    holding the smallest error otherwise."""
    a = np.asarray(angles, dtype=float)
    if a.max() < measured or a.min() > measured:
        slope = np.polyfit(np.arange(a.size), a, 1)[0]
        rising = slope > 0
        return "high" if (a.max() < measured) == rising else "low"
    if best == 0:
        return "low"
    if best == a.size - 1:
        return "high"
    return None


def _group_index(g: str) -> int:
    if len(g) == 1:
        return "abcdefg".index(g)
    return (6 + int(g[2:])) if g.startswith("g+") else -int(g[2:])


def coding_table(levels) -> pd.DataFrame:
    """Table 6: natural values of each factor at coded −α, −1, 0, 1, α."""
    a = rotatable_alpha(3)
    rows = [[z, *levels.natural(np.full(3, z))] for z in (-a, -1.0, 0.0, 1.0, a)]
    return pd.DataFrame(rows, columns=["coded_level", *FACTORS])


def ccd_table(base, levels, run, measured: float, piles: int = 1) -> pd.DataFrame:
    """Table 7: the 23 coded runs, their natural values, seeds, angles (each the mean of
    ``piles`` piles) and Y."""
    coded = central_composite(3, N_CENTRE)
    natural = levels.natural(coded)
    seeds = [SEEDS["ccd"] + k + 1 for k in range(len(natural))]
    res = run_points(base, natural, seeds, piles, run, "table 7 (CCD)")
    t = pd.DataFrame(coded, columns=[f"{c}_coded" for c in CODED])
    t.insert(0, "no", np.arange(1, len(coded) + 1))
    for j, f in enumerate(FACTORS):
        t[f] = natural[:, j]
    t["seed"] = seeds
    _pile_columns(t, res, seeds, piles)
    t["simulated_angle_deg"] = [r.angle_deg for r in res]
    t["simulated_std_deg"] = [r.std_deg for r in res]
    t["retained_beets"] = [r.retained_beets for r in res]
    t["relative_error_Y_pct"] = relative_error_pct(t.simulated_angle_deg.to_numpy(), measured)
    return t


def anova_table(surface) -> pd.DataFrame:
    """Table 8 (type III sums of squares, Design-Expert layout)."""
    rows = anova(surface, ss_type=3)
    return pd.DataFrame([dict(source=r.source, sum_of_squares=r.sum_of_squares, df=r.df,
                              mean_square=r.mean_square, f_value=r.f_value, p_value=r.p_value)
                         for r in rows])


def iso_response(surface, target: float, grid: int = 25, tol: float = 0.1):
    """Coded points of the ±α cube where ``surface`` predicts ``target`` within ``tol``
    (a grid of ``grid``³ points), and the point of the iso-surface nearest the
    centre (SLSQP on |z|² subject to prediction = target), or None if none exists."""
    a = rotatable_alpha(3)
    g = np.linspace(-a, a, grid)
    pts = np.stack(np.meshgrid(g, g, g, indexing="ij"), axis=-1).reshape(-1, 3)
    pred = surface.predict(pts)
    inside = pts[np.abs(pred - target) < tol]
    if not len(inside):
        return inside, None
    z0 = inside[np.argmin(np.linalg.norm(inside, axis=1))]
    sol = optimize.minimize(lambda z: z @ z, z0, jac=lambda z: 2 * z, method="SLSQP",
                            bounds=[(-a, a)] * 3,
                            constraints=[dict(type="eq", fun=lambda z: surface.predict(z) - target)])
    if not sol.success or abs(surface.predict(sol.x) - target) > 1e-6:
        return inside, z0
    return inside, sol.x


@dataclass(frozen=True)
class BeetBeetResult:
    """Frames of the regenerated tables and the summaries."""

    table5: pd.DataFrame
    table6: pd.DataFrame
    table7: pd.DataFrame
    table8: pd.DataFrame
    eq9: pd.DataFrame
    optimum: pd.DataFrame
    validation: pd.DataFrame
    iso_set: pd.DataFrame
    fidelity: str
    beet_steel: Interaction
    verification_pile: PileRun | None = None
    """The first verification run at the Eq. 10 optimum, with its final pile (for the figure)."""


def calibrate_beet_beet(fidelity: str = "quick", jobs: int | None = None, store=None,
                        progress: bool = True, beet_steel: Interaction = BEET_STEEL,
                        on_stage=None, ccd_piles: int | None = None) -> BeetBeetResult:
    """The whole section 3.4 pipeline (module docstring); ``store`` a folder for the
    resumable run store (a per-code-version subfolder is used).  ``ccd_piles``: piles per
    run of Table 7 (default the fidelity's :data:`PILES_PER_POINT`, as for Table 5) — more
    piles per CCD run for the model test's power, with the path kept as the fidelity's, so
    that a set replicated this way keeps its centre and its first pile of every CCD run
    (pile 0 keeps the run's seed: those runs come from the store).  ``on_stage(name, tables)``,
    if given, is called as each stage finishes — ``"steepest ascent"`` with ``table5`` and
    ``table6``, ``"ccd"`` with ``table7``, ``table8`` and ``eq9`` — so that a long
    regeneration can write its tables before its verification runs end."""
    measured = measured_angles()[0]
    if store is not None:
        store = Path(store) / code_version()
    base = repose_params(fidelity, beet_steel=beet_steel)

    def run(plist, label, fn=repose_run):
        return run_many(fn, plist, jobs=jobs, store=store, progress=progress, label=label)

    piles, n_verify = PILES_PER_POINT[fidelity], VERIFY_RUNS[fidelity]
    ccd_piles = piles if ccd_piles is None else int(ccd_piles)
    if ccd_piles < 1:
        raise ValueError(f"ccd_piles must be >= 1, got {ccd_piles}")
    table5, levels = steepest_ascent(base, run, measured, piles)
    table6 = coding_table(levels)
    if on_stage is not None:
        on_stage("steepest ascent", _with_fidelity(dict(table5=table5, table6=table6), fidelity))
    table7 = ccd_table(base, levels, run, measured, ccd_piles)
    coded = table7[[f"{c}_coded" for c in CODED]].to_numpy()
    surf_y = fit_quadratic_surface(coded, table7.relative_error_Y_pct.to_numpy(), CODED)
    surf_t = fit_quadratic_surface(coded, table7.simulated_angle_deg.to_numpy(), CODED)
    table8 = anova_table(surf_y)
    eq9 = pd.DataFrame([dict(model=m, term=t, value=v) for m, s in (("Y_pct", surf_y), ("angle_deg", surf_t))
                        for t, v in s.coefficients.items()]
                       + [dict(model=m, term="r_squared", value=s.r_squared)
                          for m, s in (("Y_pct", surf_y), ("angle_deg", surf_t))])
    if on_stage is not None:
        on_stage("ccd", _with_fidelity(dict(table7=table7, table8=table8, eq9=eq9), fidelity))
    a = rotatable_alpha(3)
    bounds = np.column_stack([levels.natural(np.full(3, -a)), levels.natural(np.full(3, a))])
    best = constrained_minima(surf_y, levels, bounds)[0]
    x_opt = np.round(best.natural, 3)
    iso_pts, z_rec = iso_response(surf_t, measured)
    iso_set = pd.DataFrame(levels.natural(iso_pts) if len(iso_pts) else np.zeros((0, 3)), columns=list(FACTORS))
    sets = [("eq10_optimum", "repose_optimum_cylinder_lift", "repose_unloading", x_opt, SEEDS["optimum"])]
    if z_rec is not None:   # the set beetdem recommends, through the same checks
        sets.append(("iso_recommended", "repose_iso_recommended_cylinder_lift",
                     "repose_unloading_iso_recommended", np.round(levels.natural(z_rec), 3),
                     SEEDS["recommended"]))
    # one call per run function, so that both sets' runs share the workers
    p_ver = [[_param(base, x, s0 + k + 1) for k in range(n_verify)] for _, _, _, x, s0 in sets]
    r_ver = run([q for ps in p_ver for q in ps], "verification runs", fn=repose_pile_run)
    unload = unloading_validation([(unload_name, x) for _, _, unload_name, x, _ in sets], fidelity,
                                  beet_steel, run)
    rows, summaries = [], []
    for i, (name, lift_name, unload_name, x, _) in enumerate(sets):
        rv = r_ver[i * n_verify:(i + 1) * n_verify]
        rows.append(_opt_rows(name, x, levels.coded(x), surf_y, surf_t, p_ver[i], rv))
        summaries.append(_summary(lift_name, x, rv, measured))
    summaries += unload
    optimum = pd.concat(rows, ignore_index=True)
    validation = pd.DataFrame(summaries)
    for frame in (table5, table6, table7, table8, eq9, optimum, validation, iso_set):
        frame["fidelity"] = fidelity
    return BeetBeetResult(table5, table6, table7, table8, eq9, optimum, validation, iso_set, fidelity,
                          beet_steel, r_ver[0])


def _with_fidelity(tables: dict, fidelity: str) -> dict:
    for frame in tables.values():
        frame["fidelity"] = fidelity
    return tables


UNLOADING_RUNS = 3
"""Unloading runs per parameter set (the paper's three repeated simulations)."""


def unloading_validation(sets, fidelity: str, beet_steel: Interaction, run) -> list[dict]:
    """The unloading validation (section 3.4.6): for each (experiment name, beet–beet
    (e, μs, μr)) in ``sets``, :data:`UNLOADING_RUNS` unloading runs of the default design
    (seeds ``SEEDS["unloading"]`` + 1, + 2, + 3), summarised against the field angle
    31.76°.  ``run(params_list, label, fn=...)`` runs them (e.g. a process pool)."""
    measured_field = measured_angles()[1]
    ubase = unloading_params(fidelity, beet_steel=beet_steel)
    u_par = [[_unload_param(ubase, x, SEEDS["unloading"] + k + 1) for k in range(UNLOADING_RUNS)]
             for _, x in sets]
    r_unl = run([q for ps in u_par for q in ps], "unloading validation", fn=unloading_run)
    n = UNLOADING_RUNS
    return [_summary(name, x, r_unl[n * i:n * (i + 1)], measured_field)
            for i, (name, x) in enumerate(sets)]


def _unload_param(base: UnloadingParams, x, seed):
    from dataclasses import replace
    bb = replace(base.beet_beet, restitution=float(x[0]), static_friction=float(x[1]),
                 rolling_friction=float(x[2]))
    return replace(base, beet_beet=bb, seed=int(seed))


def _opt_rows(name, x, z, surf_y, surf_t, plist, res) -> pd.DataFrame:
    return pd.DataFrame([dict(set=name, run=k + 1, seed=p.seed, restitution=x[0], static_friction=x[1],
                              rolling_friction=x[2], A_coded=z[0], B_coded=z[1], C_coded=z[2],
                              predicted_Y_pct=surf_y.predict(z), predicted_angle_deg=surf_t.predict(z),
                              simulated_angle_deg=r.angle_deg, simulated_std_deg=r.std_deg,
                              retained_beets=r.retained_beets)
                         for k, (p, r) in enumerate(zip(plist, res))])


def _summary(name, x, res, measured) -> dict:
    ang = np.array([r.angle_deg for r in res])
    return dict(experiment=name, n_runs=len(ang), restitution=x[0], static_friction=x[1],
                rolling_friction=x[2], measured_deg=measured, mean_deg=float(ang.mean()),
                std_deg=float(ang.std(ddof=1)), standard_error_deg=float(ang.std(ddof=1) / np.sqrt(ang.size)),
                runs_deg=";".join(f"{a:.2f}" for a in ang),
                relative_error_pct=float(relative_error_pct(ang.mean(), measured)),
                mean_first3_deg=float(ang[:3].mean()),
                relative_error_first3_pct=float(relative_error_pct(ang[:3].mean(), measured)))


def insensitivity_study(jobs: int | None = None, store=None, progress: bool = True,
                        beet_steel: Interaction = BEET_STEEL, speeds=(0.1, 0.05, 0.025), seeds=(0, 1, 2, 3, 4)) -> pd.DataFrame:
    """Angle at the paper's beet–beet parameters for both fidelities (number of beets and
    cylinder) × lift ``speeds`` [m/s] × packing ``seeds`` — issue 6's check that the
    angle depends on neither by more than 0.5°.  One row per run.  The recorded study
    (reference/regenerated/repose_insensitivity.csv, NOTES.md) used these speeds and seeds
    through bench/repose_study.py."""
    from dataclasses import replace

    plist, rows = [], []
    for fid in ("quick", "full"):
        for speed in speeds:
            for seed in seeds:
                p = replace(repose_params(fid, beet_steel=beet_steel), lift_speed=float(speed), seed=int(seed))
                plist.append(p)
                rows.append(dict(fidelity=fid, n_beets=p.n_beets, cylinder_radius_mm=p.cylinder_radius * 1e3,
                                 lift_speed_mm_s=speed * 1e3, seed=seed))
    if store is not None:
        store = Path(store) / code_version()
    res = run_many(repose_run, plist, jobs=jobs, store=store, progress=progress, label="insensitivity")
    for r, row in zip(res, rows):
        row.update(angle_deg=r.angle_deg, std_deg=r.std_deg, retained_beets=r.retained_beets,
                   wall_seconds=r.wall_seconds)
    return pd.DataFrame(rows)
