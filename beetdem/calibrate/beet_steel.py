"""The paper's beet–steel calibration (Sections 2.2.1, 3.1–3.3): sweeps, Eqs. 6–8, validation.

1. **Sweeps** (the paper's designs): Table 2, drop at H0 = 450 mm over
   e = 0.41, 0.45, 0.49, 0.53, 0.56 (20 replicates each — the paper does not say
   how many it ran; the mean is used); Table 3, tilting plate over
   μs = 0.55 … 0.95 (7 values × 5 replicates, e = 0.517, μr = 0); Table 4,
   incline rolling over μr = 0.090 … 0.130 (7 × 20, e = 0.517, μs = 0.757).
   Tables 2 and 4 take :data:`SHAPE_SWEEP_REPLICATES` = 20: their responses
   spread ~12 % between orientation seeds and the means of seeds 0–4 sat 10–17 %
   above the 20-seed means (drop_study_orientation.csv), a bias the inversion
   carried into the calibrated value; sliding spreads 0.015° and keeps 5.
   Replicate k has seed k (orientation perturbation only).
2. **Fit** y = a x² + b x + c to the replicate means (:func:`beetdem.stats.fit_quadratic`)
   and **invert** it at the *measured* bench values 108.84 mm, 37.14°, 656.3 mm.
3. **Extension**: if a target lies outside the range of the replicate means
   over the paper's design, the design is extended on the side the target
   lies, one step at a time with the design's end spacing (e.g. 0.56 → 0.59 →
   0.62 …), at most ``MAX_EXTENSION`` steps; the extension is recorded (rows
   marked ``extension``); the paper's rows stay in the comparison with the paper.
   The quadratic is fitted to as many consecutive rows as the paper's design has
   (7 for Table 4), the window centred on where the means cross the target
   (:func:`fit_window`): one quadratic over the paper's range *plus* six extension
   steps misplaced the target by ~8 % of the rolling distance (NOTES.md), while the
   paper's own quadratic spans its 7-point design around its target.  An extended
   sweep goes on by the same step until that window has its full half-width on both
   sides of the crossing (:func:`window_shortfall`): with the crossing at the end of
   the table the window was clamped, the target sat at its edge, and the rolling
   validation came out 8.7 % short (NOTES.md, "Fit window").  Without an
   extension the window is the whole design, as in the paper.  Where the quadratic
   misses a row that brackets the target by more than :data:`LACK_OF_FIT_SE`
   standard errors, it does not describe the response there and the target is
   inverted by linear interpolation between the bracketing rows instead
   (:func:`lack_of_fit_at_bracket`; Table 4's rows are S-shaped), after the interval
   between them has been refined to quarter steps (:func:`_refine_bracket`, rule vi;
   the response is convex there).
4. **Validation** at the calibrated value, every other setting as in its
   sweep: drop at H0 = 400, 450, 500 mm, sliding, rolling, each with
   :class:`ValidationRuns` independent replicates (seeds 1000, 1001, …; default
   :data:`VALIDATION_RUNS` = 160 per height, 3, 200; the paper ran 3 per height,
   3 and 5: :data:`PAPER_VALIDATION_RUNS`); relative
   errors (Eq. 5) of the means against the measured means, each mean reported
   with its standard error s/√n so a reader sees whether a 2 % claim is
   resolvable (``reference/regenerated/drop_study_replicates.csv`` and
   ``roll_study_replicates.csv`` hold the replicate spread at the calibrated
   values that the default counts are chosen from).

All runs go through :func:`beetdem.calibrate.runner.run_many`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from beetdem.calibrate.runner import run_many
from beetdem.calibrate.sweep_fit import (LACK_OF_FIT_SE, SweepRow, bracketing_rows, fit_window,  # noqa: F401
                                        interpolate_between, lack_of_fit_at_bracket, window_shortfall)
from beetdem.experiments import drop, roll, slide
from beetdem.reference import load_paper_table, quantities
from beetdem.stats import QuadraticCurve, fit_quadratic, relative_error_pct

__all__ = ["SWEEPS", "SweepSpec", "SweepTable", "BeetSteelCalibration", "run_sweep",
           "calibrate_beet_steel", "measured_targets", "ValidationRuns", "PAPER_VALIDATION_RUNS",
           "VALIDATION_RUNS"]

MAX_EXTENSION = 8
REPLICATES = 5
SHAPE_SWEEP_REPLICATES = 20   # Tables 2 and 4: see the module docstring, item 1
BRACKET_REPLICATES = 100
"""Tables 2 and 4: the two rows that bracket the target are re-run with this many seeds
before the fit (NOTES.md, "Fit window", rule v): near the target the rolling response is
steep, and 20 seeds per row leave a standard error larger than the 2 % claim allows."""
REFINE_DIVISIONS = 4
"""A linearly inverted table (rule iv) has the interval between its bracketing rows cut into
this many equal steps before the inverse (NOTES.md, "Fit window", rule vi): the response is
convex there and a chord's error falls with the square of its length."""
VALIDATION_SEED = 1000


@dataclass(frozen=True)
class ValidationRuns:
    """Independent replicates of each validation experiment (seeds VALIDATION_SEED, +1, …).

    drop   runs per drop height (400, 450, 500 mm)
    slide  tilting-plate runs
    roll   incline-rolling runs
    """

    drop: int = 3
    slide: int = 3
    roll: int = 5

    def __post_init__(self):
        for name in ("drop", "slide", "roll"):
            n = getattr(self, name)
            if not (isinstance(n, int) and n >= 2):
                raise ValueError(f"validation runs for {name} must be an integer >= 2 "
                                 f"(a standard error needs two), got {n!r}")


PAPER_VALIDATION_RUNS = ValidationRuns(drop=3, slide=3, roll=5)   # Sections 3.1-3.3
# beetdem's default: replicate std at the calibrated values, measured with 40 seeds per drop
# height and 80 rolls (drop_study_replicates.csv, roll_study_replicates.csv; commit 07bd0b8):
# drop 11-13 mm (CV 12 %), roll 73 mm (CV 12 %), slide 0.015 deg.  Standard error s/sqrt(n) of
# the mean: roll 150 runs -> 0.9 % of 656.3 mm; drop 40 per height -> 1.7-1.8 %; slide 3 runs
# -> 0.02 %.  Since session 5 a drop costs 0.03 s instead of 0.26-0.37 s, so the counts follow
# the rule n >= (s / 0.01 target)^2 with the std measured in the committed validation at the
# final calibrated values (drop 11.3 / 12.4 / 13.6 mm, roll 87.7 mm -> 138 drops, 179 rolls)
# plus 15 % for the uncertainty of s (NOTES.md, "Precision of the validation").
VALIDATION_RUNS = ValidationRuns(drop=160, slide=3, roll=200)


@dataclass(frozen=True)
class SweepSpec:
    """One sweep: which experiment, which parameter, the paper's design, the response."""

    name: str          # "table2" | "table3" | "table4"
    equation: str      # "eq6" | "eq7" | "eq8"
    parameter: str     # params field swept
    design: tuple      # the paper's x values
    response: str      # result field
    unit_scale: float  # result (SI) -> reported unit (mm or deg)
    unit: str
    x_column: str
    y_column: str
    replicates: int = REPLICATES
    bracket_replicates: int = 0   # > replicates: the rows bracketing the target are re-run with this many


SWEEPS = {
    "table2": SweepSpec("table2", "eq6", "restitution", (0.41, 0.45, 0.49, 0.53, 0.56),
                        "rebound_height", 1e3, "mm", "restitution_x1", "rebound_height_y1_mm",
                        SHAPE_SWEEP_REPLICATES, BRACKET_REPLICATES),
    "table3": SweepSpec("table3", "eq7", "static_friction",
                        (0.55, 0.62, 0.69, 0.76, 0.83, 0.90, 0.95), "sliding_angle_deg", 1.0,
                        "deg", "static_friction_x2", "inclination_angle_y2_deg"),
    "table4": SweepSpec("table4", "eq8", "rolling_friction",
                        (0.090, 0.097, 0.103, 0.110, 0.117, 0.123, 0.130), "rolling_distance",
                        1e3, "mm", "rolling_friction_x3", "rolling_distance_y3_mm",
                        SHAPE_SWEEP_REPLICATES, BRACKET_REPLICATES),
}

_EXPERIMENT = {"table2": (drop.run_drop, drop.DropParams()),
               "table3": (slide.run_slide, slide.SlideParams()),
               "table4": (roll.run_roll, roll.RollParams())}


def measured_targets() -> dict[str, float]:
    """The bench values the sweeps are inverted at (reported units), from reference/paper."""
    bench = quantities("measured_bench")
    rebound = load_paper_table("measured_rebound", ("drop_height_H0_mm", "rebound_mean_H1_mm"))
    h0 = float(bench["rebound_range_drop_height_H0_mm"])
    row = rebound[rebound["drop_height_H0_mm"] == h0]
    return {"table2": float(row["rebound_mean_H1_mm"].iloc[0]),
            "table3": float(bench["sliding_angle_alpha_deg"]),
            "table4": float(bench["rolling_horizontal_distance_L_mm"])}


@dataclass(frozen=True)
class SweepTable:
    spec: SweepSpec
    rows: tuple
    curve: QuadraticCurve
    target: float
    calibrated: float
    extended: str  # "" or a sentence saying how the design was extended
    inverse: str = "quadratic"  # "quadratic" | "linear between refined rows" (rules iv, vi)


def _params_for(spec: SweepSpec, x: float, seeds) -> list:
    fn, base = _EXPERIMENT[spec.name]
    return [replace(base, **{spec.parameter: float(x)}, seed=int(s)) for s in seeds]


def run_sweep(spec: SweepSpec, xs, jobs=None, store=None, progress=True,
              replicates: int | None = None) -> list[SweepRow]:
    """Run ``replicates`` (default ``spec.replicates``) replicates, seeds 0…, at each x;
    per-x means and sample std (reported units)."""
    fn = _EXPERIMENT[spec.name][0]
    n = int(replicates or spec.replicates)
    xs = [float(x) for x in xs]
    params = [q for x in xs for q in _params_for(spec, x, range(n))]
    results = run_many(fn, params, jobs=jobs, store=store, progress=progress, label=spec.name)
    rows = []
    for k, x in enumerate(xs):
        vals = np.array([getattr(r, spec.response) * spec.unit_scale
                         for r in results[k * n:(k + 1) * n]])
        source = "paper design" if any(math.isclose(x, d) for d in spec.design) else "extension"
        rows.append(SweepRow(x, float(vals.mean()), float(vals.std(ddof=1)) if len(vals) > 1 else 0.0,
                             tuple(float(v) for v in vals), source))
    return rows


def _extension_step(design, side: str) -> float:
    d = np.diff(np.asarray(design, float))
    return float(d[-1] if side == "up" else d[0])


def sweep_and_fit(spec: SweepSpec, target: float, jobs=None, store=None,
                  progress=True) -> SweepTable:
    """The paper's design, extended with its end spacing until the target is bracketed."""
    xs = list(spec.design)
    rows = run_sweep(spec, xs, jobs, store, progress)
    note = ""
    for _ in range(MAX_EXTENSION):
        means = np.array([r.mean for r in rows])
        if means.min() <= target <= means.max():
            break
        increasing = np.polyfit([r.x for r in rows], means, 1)[0] > 0
        side = "up" if (target > means.max()) == increasing else "down"
        step = _extension_step(spec.design, side)
        edge = max(r.x for r in rows) if side == "up" else min(r.x for r in rows)
        x_new = round(edge + step if side == "up" else edge - step, 6)
        if x_new <= 0 or (spec.parameter == "restitution" and x_new > 1.0):
            break
        rows = sorted(rows + run_sweep(spec, [x_new], jobs, store, progress), key=lambda r: r.x)
        ext = [r.x for r in rows if r.source == "extension"]
        note = (f"target {target:g} {spec.unit} outside the means over the paper's design; "
                f"extended {'upwards' if side == 'up' else 'downwards'} by {abs(step):g} "
                f"to x = {', '.join(f'{x:g}' for x in ext)}")
    if note:
        rows, note = _centre_window(spec, rows, target, jobs, store, progress, note)
    rows, note = _densify_bracket(spec, rows, target, jobs, store, progress, note)
    window = fit_window(rows, target, len(spec.design))
    curve = fit_quadratic([r.x for r in window], [r.mean for r in window])
    calibrated, inverse = curve.inverse(target), "quadratic"
    if len(window) < len(rows):
        note += (f"; quadratic fitted to the {len(window)} rows x = {window[0].x:g} … "
                 f"{window[-1].x:g} around the target")
    miss = lack_of_fit_at_bracket(rows, curve, target)
    if miss is not None:
        (lo, hi), z = miss
        note += (f"; the quadratic misses the bracketing rows by {z:.1f} standard errors "
                 f"(> {LACK_OF_FIT_SE:g}), so the target is inverted by linear interpolation "
                 f"between x = {lo.x:g} and {hi.x:g}")
        rows, (lo, hi), note = _refine_bracket(spec, rows, lo, hi, target, jobs, store, progress, note)
        calibrated, inverse = interpolate_between(lo, hi, target), "linear between refined rows"
    return SweepTable(spec, tuple(rows), curve, target, float(calibrated), note.removeprefix("; "), inverse)


def _densify_bracket(spec: SweepSpec, rows, target, jobs, store, progress, note):
    """Re-run the two rows that bracket the target with ``spec.bracket_replicates`` seeds
    (0…, so the first ``spec.replicates`` are the same runs); repeated if the denser means
    bracket the target elsewhere (rule v)."""
    if spec.bracket_replicates <= spec.replicates:
        return rows, note
    dense = []
    for _ in range(3):
        pair = bracketing_rows(rows, target)
        todo = [r.x for r in (pair or ()) if len(r.values) < spec.bracket_replicates]
        if not todo:
            break
        new = {r.x: r for r in run_sweep(spec, todo, jobs, store, progress, spec.bracket_replicates)}
        rows = [new.get(r.x, r) for r in rows]
        dense += todo
    if dense:
        note += (f"; rows x = {', '.join(f'{x:g}' for x in dense)} (bracketing the target) re-run with "
                 f"{spec.bracket_replicates} seeds")
    return rows, note.removeprefix("; ")


def _refine_bracket(spec: SweepSpec, rows, lo: SweepRow, hi: SweepRow, target, jobs, store,
                    progress, note):
    """Rule (vi): run the :data:`REFINE_DIVISIONS` − 1 interior points of the interval between
    the bracketing rows ``lo`` and ``hi`` with the bracketing rows' seed count (seeds 0…) and
    return (all rows, the adjacent pair of the refined interval whose means first bracket the
    target, note).  The new rows have source ``refinement``: they are kept out of the fit
    window and the comparison with the paper, so the quadratic above is unchanged."""
    n = max(spec.replicates, spec.bracket_replicates)
    xs = [round(lo.x + k * (hi.x - lo.x) / REFINE_DIVISIONS, 9) for k in range(1, REFINE_DIVISIONS)]
    new = [replace(r, source="refinement") for r in run_sweep(spec, xs, jobs, store, progress, n)]
    pair = bracketing_rows([lo, *new, hi], target)
    note += (f"; the interval refined at x = {', '.join(f'{x:g}' for x in xs)} with {n} seeds each "
             f"(rule vi), and the target interpolated between x = {pair[0].x:g} and {pair[1].x:g}")
    return sorted([*rows, *new], key=lambda r: r.x), pair, note


def _centre_window(spec: SweepSpec, rows, target, jobs, store, progress, note):
    """Extend a sweep that had to be extended to bracket the target until the fit window
    (:func:`fit_window`) has its full half-width on the extension side too, so the quadratic
    is not fitted with the target at its window's edge (NOTES.md, "Fit window")."""
    added = []
    for _ in range(MAX_EXTENSION):
        below, above = window_shortfall(rows, target, len(spec.design))
        if below == above == 0:
            break
        side = "down" if below else "up"
        step = abs(_extension_step(spec.design, side))
        edge = min(r.x for r in rows) if side == "down" else max(r.x for r in rows)
        x_new = round(edge - step if side == "down" else edge + step, 6)
        if x_new <= 0 or (spec.parameter == "restitution" and x_new > 1.0):
            break
        rows = sorted(rows + run_sweep(spec, [x_new], jobs, store, progress), key=lambda r: r.x)
        added.append(x_new)
    if added:
        note += (f"; then by {len(added)} more step(s) to x = {', '.join(f'{x:g}' for x in added)} "
                 f"so that the fit window is centred on the target")
    return rows, note


@dataclass(frozen=True)
class ValidationRow:
    experiment: str
    parameter: str
    parameter_value: float
    drop_height_mm: float | None
    measured: float
    unit: str
    runs: tuple
    mean: float
    std: float
    standard_error: float      # std / √n [unit]
    relative_error_pct: float


@dataclass(frozen=True)
class BeetSteelCalibration:
    tables: dict
    restitution: float
    static_friction: float
    rolling_friction: float
    validation: tuple = field(default_factory=tuple)


def run_validation(e: float, mu_s: float, mu_r: float, jobs=None, store=None,
                   progress=True, runs: ValidationRuns = VALIDATION_RUNS) -> list[ValidationRow]:
    """The validation runs at the calibrated values, ``runs`` replicates each (module docstring)."""
    rebound = load_paper_table("measured_rebound", ("drop_height_H0_mm", "rebound_mean_H1_mm"))
    targets = measured_targets()

    def seeds(n):
        return range(VALIDATION_SEED, VALIDATION_SEED + n)

    cases = []  # (experiment, fn, params list, response, scale, unit, measured, height, parameter, value)
    for h0_mm, h1_mm in zip(rebound["drop_height_H0_mm"], rebound["rebound_mean_H1_mm"]):
        ps = [drop.DropParams(height=float(h0_mm) / 1e3, restitution=e, seed=s) for s in seeds(runs.drop)]
        cases.append((f"rebound_beet_steel_{int(h0_mm)}", drop.run_drop, ps, "rebound_height", 1e3,
                      "mm", float(h1_mm), float(h0_mm), "restitution", e))
    cases.append(("sliding_beet_steel", slide.run_slide,
                  [slide.SlideParams(static_friction=mu_s, seed=s) for s in seeds(runs.slide)],
                  "sliding_angle_deg", 1.0, "deg", targets["table3"], None, "static_friction", mu_s))
    cases.append(("rolling_beet_steel", roll.run_roll,
                  [roll.RollParams(rolling_friction=mu_r, seed=s) for s in seeds(runs.roll)],
                  "rolling_distance", 1e3, "mm", targets["table4"], None, "rolling_friction", mu_r))
    rows = []
    for name, fn, ps, response, scale, unit, measured, h0, pname, pval in cases:
        res = run_many(fn, ps, jobs=jobs, store=store, progress=progress, label=name)
        vals = np.array([getattr(r, response) * scale for r in res])
        mean, std = float(vals.mean()), float(vals.std(ddof=1))
        rows.append(ValidationRow(name, pname, float(pval), h0, measured, unit,
                                  tuple(float(v) for v in vals), mean, std, std / math.sqrt(len(vals)),
                                  float(relative_error_pct(mean, measured))))
    return rows


def geometry_key() -> str:
    """First 12 hex digits of the SHA-256 of the committed clump and pair template files."""
    import hashlib

    from beetdem.geometry.templates import CLUMP_FILE, PAIR_FILE, REFERENCE_DIR
    h = hashlib.sha256()
    for name in (CLUMP_FILE, PAIR_FILE):
        h.update((REFERENCE_DIR / name).read_bytes())
    return h.hexdigest()[:12]


def calibrate_beet_steel(jobs=None, store=None, progress=True,
                         validation_runs: ValidationRuns = VALIDATION_RUNS) -> BeetSteelCalibration:
    """Sweeps, fits, inversion at the measured targets, and validation (Sections 3.1–3.3).

    ``validation_runs``: replicates of each validation experiment (:class:`ValidationRuns`).

    ``store`` (a directory) is used through its sub-directory ``geometry-<key>``
    (:func:`geometry_key`), so runs made with other template files are never reused.
    """
    if store is not None:
        from pathlib import Path
        store = Path(store) / f"geometry-{geometry_key()}"
    targets = measured_targets()
    tables = {name: sweep_and_fit(spec, targets[name], jobs, store, progress)
              for name, spec in SWEEPS.items()}
    e, mu_s, mu_r = (tables[k].calibrated for k in ("table2", "table3", "table4"))
    validation = run_validation(e, mu_s, mu_r, jobs, store, progress, validation_runs)
    return BeetSteelCalibration(tables, e, mu_s, mu_r, tuple(validation))


# ---- tables for writing and printing -------------------------------------------------------
def table_frame(table: SweepTable):
    """One regenerated table (Table 2, 3 or 4) as a DataFrame, reported units."""
    import pandas as pd

    s = table.spec
    return pd.DataFrame({
        "no": range(1, len(table.rows) + 1),
        s.x_column: [r.x for r in table.rows],
        s.y_column: [round(r.mean, 4) for r in table.rows],
        f"std_{s.unit}": [round(r.std, 4) for r in table.rows],
        "replicates": [len(r.values) for r in table.rows],
        "source": [r.source for r in table.rows],
        f"runs_{s.unit}": [" ".join(f"{v:.4f}" for v in r.values) for r in table.rows],
    })


def fits_frame(cal: BeetSteelCalibration):
    import pandas as pd

    return pd.DataFrame([{"table": k, "equation": t.spec.equation, "parameter": t.spec.parameter,
                          "a_x2": t.curve.a, "b_x": t.curve.b, "c": t.curve.c,
                          "r_squared": t.curve.r_squared, "x_min": t.curve.x_min,
                          "x_max": t.curve.x_max, "target_y": t.target, "unit": t.spec.unit,
                          "solved_x": t.calibrated, "inverse": t.inverse, "extension": t.extended}
                         for k, t in cal.tables.items()])


def validation_frame(cal: BeetSteelCalibration):
    import pandas as pd

    return pd.DataFrame([{"experiment": v.experiment, "parameter": v.parameter,
                          "parameter_value": v.parameter_value,
                          "drop_height_H0_mm": v.drop_height_mm, "n_runs": len(v.runs),
                          "measured": v.measured, "unit": v.unit, "simulated_mean": round(v.mean, 4),
                          "simulated_std": round(v.std, 4),
                          "standard_error": round(v.standard_error, 4),
                          "standard_error_pct": round(100.0 * v.standard_error / abs(v.measured), 4),
                          "relative_error_pct": round(v.relative_error_pct, 4),
                          "runs": " ".join(f"{x:.4f}" for x in v.runs)} for v in cal.validation])


def calibrated_frame(cal: BeetSteelCalibration):
    import pandas as pd

    return pd.DataFrame([{"restitution": cal.restitution, "static_friction": cal.static_friction,
                          "rolling_friction": cal.rolling_friction}])


def plot_fits(cal: BeetSteelCalibration, outdir) -> list:
    """The three fit curves with their points and the target (the paper's Figs. 6–8), as PNGs."""
    from pathlib import Path
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as exc:  # optional extra
        raise RuntimeError("--plot needs matplotlib (pip install matplotlib)") from exc
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    figs = {"table2": "fig6_restitution.png", "table3": "fig7_static_friction.png",
            "table4": "fig8_rolling_friction.png"}
    written = []
    for key, t in cal.tables.items():
        fig, ax = plt.subplots(figsize=(5, 3.6))
        xs = np.array([r.x for r in t.rows])
        ax.errorbar(xs, [r.mean for r in t.rows], yerr=[r.std for r in t.rows], fmt="o", label="beetdem")
        grid = np.linspace(xs.min(), xs.max(), 200)
        ax.plot(grid, t.curve(grid), "-", label=f"fit, R² = {t.curve.r_squared:.4f}")
        ax.axhline(t.target, ls="--", c="grey", label=f"measured {t.target:g} {t.spec.unit}")
        ax.axvline(t.calibrated, ls=":", c="k", label=f"{t.spec.parameter} = {t.calibrated:.3f}")
        ax.set_xlabel(t.spec.parameter)
        ax.set_ylabel(f"{t.spec.response} [{t.spec.unit}]")
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(outdir / figs[key], dpi=120)
        plt.close(fig)
        written.append(outdir / figs[key])
    return written
