"""Writing the regenerated beet–beet tables (reference/regenerated/) with their provenance.

Files (plain CSV, read by :func:`beetdem.reference.load_table`), each with a
sidecar ``<name>.meta.json`` (generator, UTC date, git commit and dirty files,
fidelity, code version of the runs) — the format of scripts/regenerate_reference.py:

table5.csv               steepest-ascent path (+ extensions), angles, Eq. 5 errors, ``bracketed``,
                         ``stop_reason``, ``is_best`` (= the group chosen as centre)
table6.csv               coded levels −1.682 … 1.682 in natural units
table7.csv               the 23 CCD runs: coded and natural factors, seed, angle, Y
table8.csv               ANOVA of Eq. 9 (type III SS, lack of fit, pure error)
beet_beet_eq9.csv        coefficients of the Y model and of the angle model, R²
beet_beet_optimum.csv    verification runs at the Eq. 10 optimum and the recommended iso-response point
beet_beet_validation.csv mean, std and Eq. 5 error of the verification and unloading runs
beet_beet_iso_set.csv    grid points of the ±α cube where the angle model predicts 31.41°
beet_beet_power.csv      derived from table7.csv (:func:`write_power_table`): power of the
                         model F test (p < 0.01) with the piles per run used, and the piles
                         per run an 80 % power would need (:mod:`beetdem.stats.power`)
"""

from __future__ import annotations

import datetime as _dt
import json
import subprocess
import sys
from pathlib import Path

import numpy as np

from beetdem.calibrate.beet_beet import BeetBeetResult, code_version

FILES = ("table5", "table6", "table7", "table8", "beet_beet_eq9", "beet_beet_optimum",
         "beet_beet_validation", "beet_beet_iso_set")


def frames(result: BeetBeetResult) -> dict:
    """The tables to write, by file stem."""
    staged = stage_frames(dict(table5=result.table5, table6=result.table6, table7=result.table7,
                               table8=result.table8, eq9=result.eq9))
    return {**staged, "beet_beet_optimum": result.optimum, "beet_beet_validation": result.validation,
            "beet_beet_iso_set": result.iso_set}


def git_state(root: Path) -> dict:
    def git(*a):
        try:
            return subprocess.run(["git", *a], cwd=root, capture_output=True, text=True,
                                  timeout=30).stdout
        except (OSError, subprocess.SubprocessError):
            return ""
    # porcelain lines are "XY path": strip only the line ends, or the first path loses a letter
    return {"commit": git("rev-parse", "HEAD").strip(),
            "dirty_files": [ln[3:] for ln in git("status", "--porcelain", "--untracked-files=no").splitlines()
                            if ln.strip()]}


def write_tables(result: BeetBeetResult, outdir, generator: str, settings: dict | None = None) -> list[Path]:
    """Write every table of ``result`` and its sidecar into ``outdir``; returns the paths."""
    return write_frames(frames(result), outdir, result.fidelity, result.beet_steel, generator, settings)


def stage_frames(stage_tables: dict) -> dict:
    """The files of a finished stage of :func:`~beetdem.calibrate.beet_beet.calibrate_beet_beet`
    (its ``on_stage`` tables: ``table5`` and ``table6`` after the path, ``table7``, ``table8``
    and ``eq9`` after the CCD), by file stem."""
    out = {}
    for name, frame in stage_tables.items():
        if name == "table5":
            frame = frame.copy()
            frame["is_best"] = frame["chosen_as_centre"]
        out["beet_beet_eq9" if name == "eq9" else name] = frame
    unknown = set(out) - set(FILES)
    if unknown:
        raise ValueError(f"not a regenerated beet–beet table: {sorted(unknown)}")
    return out


def write_frames(tables: dict, outdir, fidelity: str, beet_steel, generator: str,
                 settings: dict | None = None, stage: str | None = None) -> list[Path]:
    """Write ``tables`` (file stem -> frame) and their sidecars into ``outdir``.  ``stage``:
    the pipeline stage that had just finished, written into the sidecars of tables written
    before the whole pipeline ended (``None`` once it has)."""
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    root = Path(__file__).resolve().parents[2]
    meta = {"generator": generator,
            "date_utc": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
            "git": git_state(root), "python": sys.version.split()[0], "fidelity": fidelity,
            "code_version": code_version(),
            "beet_steel": {"restitution": beet_steel.restitution,
                           "static_friction": beet_steel.static_friction,
                           "rolling_friction": beet_steel.rolling_friction},
            "settings": settings or {}}
    if stage is not None:
        meta["written_after_stage"] = stage
    written = []
    for name, frame in tables.items():
        path = outdir / f"{name}.csv"
        frame.to_csv(path, index=False, float_format=_float_format)
        side = path.with_suffix(".meta.json")
        side.write_text(json.dumps(dict(meta, file=path.name), indent=1, sort_keys=True, default=str) + "\n")
        written += [path, side]
    return written


POWER_ALPHA = 0.01     # the acceptance's "model significant at p < 0.01"
POWER_TARGET = 0.8


def power_frame(table7, measured_deg: float):
    """Planning figures of the CCD's model test for the Y model (Table 8) and the angle model,
    from the 23 runs of ``table7`` (each the mean of ``piles`` piles)."""
    import pandas as pd

    from beetdem.stats import anova, fit_quadratic_surface
    from beetdem.stats.power import replicates_for_power

    piles = {int(p) for p in table7["piles"]}
    if len(piles) != 1:
        raise ValueError(f"table7 mixes runs of {sorted(piles)} piles; the estimate needs one count")
    n_piles = piles.pop()
    coded = table7[["A_coded", "B_coded", "C_coded"]].to_numpy(float)
    rows = []
    for model, column in (("Y_pct", "relative_error_Y_pct"), ("angle_deg", "simulated_angle_deg")):
        table = {r.source: r for r in anova(fit_quadratic_surface(coded, table7[column].to_numpy(float),
                                                                  names=("A", "B", "C")))}
        m, res, pe = table["Model"], table["Residual"], table["Pure error"]
        plan = replicates_for_power(m.sum_of_squares, m.df, res.df, pe.mean_square, n_piles,
                                    POWER_ALPHA, POWER_TARGET)
        rows.append({"model": model, "model_p_value": m.p_value, "ss_model": m.sum_of_squares,
                     "df_model": m.df, "df_residual": res.df, "ms_pure_error": pe.mean_square,
                     "ss_signal_estimate": plan.ss_signal, "one_pile_variance": plan.replicate_variance,
                     "piles_per_run": plan.replicates_used, "alpha": plan.alpha,
                     "power_with_piles_used": plan.power_used, "target_power": plan.target_power,
                     "piles_per_run_needed": plan.replicates_needed if plan.replicates_needed else np.nan,
                     "measured_deg": measured_deg})
    frame = pd.DataFrame(rows)
    if "fidelity" in table7:
        frame["fidelity"] = table7["fidelity"].iloc[0]
    return frame


def write_power_table(outdir, generator: str = "beetdem.calibrate.beet_beet_tables.write_power_table") -> list[Path]:
    """Derive ``beet_beet_power.csv`` (:func:`power_frame`) from ``outdir/table7.csv``."""
    import pandas as pd

    from beetdem.calibrate.beet_beet import measured_angles

    outdir = Path(outdir)
    frame = power_frame(pd.read_csv(outdir / "table7.csv"), measured_angles()[0])
    path = outdir / "beet_beet_power.csv"
    frame.to_csv(path, index=False, float_format=_float_format)
    root = Path(__file__).resolve().parents[2]
    meta = {"generator": generator, "derived_from": "table7.csv",
            "date_utc": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
            "git": git_state(root), "python": sys.version.split()[0], "alpha": POWER_ALPHA,
            "target_power": POWER_TARGET, "method": "beetdem.stats.power (noncentral F, moments)",
            "fidelity": str(frame["fidelity"].iloc[0]) if "fidelity" in frame else "", "file": path.name}
    side = path.with_suffix(".meta.json")
    side.write_text(json.dumps(meta, indent=1, sort_keys=True, default=str) + "\n")
    return [path, side]


def rerun_unloading_validation(outdir, jobs: int | None = None, store=None, progress: bool = True,
                               generator: str = "beetdem.calibrate.beet_beet_tables."
                                                "rerun_unloading_validation") -> list[Path]:
    """Re-run only the unloading rows of ``outdir/beet_beet_validation.csv`` with the current
    default unloading design, for the parameter sets and beet–steel values those rows
    were computed with (taken from the file and its sidecar), and write them back in
    place — what ``beetdem reproduce`` would write for them now, without re-running the
    cylinder-lifting chain.  The sidecar records the re-run under ``unloading_rows``."""
    import pandas as pd

    from beetdem.calibrate.beet_beet import unloading_validation
    from beetdem.calibrate.runner import run_many
    from beetdem.materials import Interaction

    outdir = Path(outdir)
    path = outdir / "beet_beet_validation.csv"
    side = path.with_suffix(".meta.json")
    frame, meta = pd.read_csv(path), json.loads(side.read_text())
    steel = Interaction(**meta["beet_steel"])
    fidelity = str(frame["fidelity"].iloc[0])
    unload = frame.experiment.str.startswith("repose_unloading")
    if not unload.any():
        raise ValueError(f"{path} has no unloading rows")
    sets = [(r.experiment, (float(r.restitution), float(r.static_friction), float(r.rolling_friction)))
            for r in frame[unload].itertuples()]

    if store is not None:
        store = Path(store) / code_version()

    def run(plist, label, fn):
        return run_many(fn, plist, jobs=jobs, store=store, progress=progress, label=label)

    new = pd.DataFrame(unloading_validation(sets, fidelity, steel, run)).assign(fidelity=fidelity)
    frame = pd.concat([frame[~unload], new], ignore_index=True)[frame.columns]
    frame.to_csv(path, index=False, float_format=_float_format)
    root = Path(__file__).resolve().parents[2]
    meta["unloading_rows"] = {
        "generator": generator, "experiments": [name for name, _ in sets],
        "date_utc": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "git": git_state(root), "code_version": code_version(),
        "note": "unloading rows re-run with the default unloading design of this commit; "
                "the other rows are those of the run described above"}
    side.write_text(json.dumps(meta, indent=1, sort_keys=True, default=str) + "\n")
    return [path, side]


def format_power(outdir) -> str:
    """One line per model from ``outdir/beet_beet_power.csv`` (:func:`write_power_table`)."""
    import pandas as pd

    frame = pd.read_csv(Path(outdir) / "beet_beet_power.csv")
    lines = []
    for _, r in frame.iterrows():
        need = ("no replicate count (no signal above the noise)" if pd.isna(r.piles_per_run_needed)
                else f"{int(r.piles_per_run_needed)} piles per run")
        lines.append(f"power of the {r.model} model test (p < {r.alpha:g}) with {int(r.piles_per_run)} "
                     f"piles per run: {r.power_with_piles_used:.2f}; {r.target_power:.0%} power needs {need}")
    return "\n".join(lines)


def _float_format(x) -> str:
    return f"{x:.6g}" if np.isfinite(x) else ""


def format_summary(result: BeetBeetResult) -> str:
    """A short text summary of the pipeline's outcome."""
    lines = [f"beet–beet calibration ({result.fidelity} fidelity; beet–steel e = "
             f"{result.beet_steel.restitution:.3f}, μs = {result.beet_steel.static_friction:.3f}, "
             f"μr = {result.beet_steel.rolling_friction:.3f})"]
    t5 = result.table5
    lines.append("Table 5: " + ", ".join(f"{g} {a:.2f}° ({e:.2f} %)" for g, a, e in
                                         zip(t5.group, t5.simulated_angle_deg, t5.relative_error_pct)))
    t8 = result.table8.set_index("source")
    for src in ("Model", "Lack of fit"):
        if src in t8.index:
            lines.append(f"Table 8 {src}: F = {t8.loc[src, 'f_value']:.3g}, p = {t8.loc[src, 'p_value']:.3g}")
    for _, v in result.validation.iterrows():
        lines.append(f"{v.experiment}: e = {v.restitution:.3f}, μs = {v.static_friction:.3f}, "
                     f"μr = {v.rolling_friction:.3f}: {v.runs_deg} -> mean {v.mean_deg:.2f}° "
                     f"± {v.std_deg:.2f}, vs {v.measured_deg:.2f}°: {v.relative_error_pct:.2f} %")
    return "\n".join(lines)
