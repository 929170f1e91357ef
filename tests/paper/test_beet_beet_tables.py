"""The committed beet–beet tables (reference/regenerated/table5–8, optimum, validation):
their internal consistency, the paper's claims under reference/tolerances.toml, and
two runs re-simulated to show they come from the current code.

The committed sets, each test run on all: ``full`` (reference/regenerated: three 250-beet
piles per run, the one-hour preview), ``large`` (reference/regenerated/large: one
1000-beet pile per run, NOTES.md "Large fidelity") and ``large-ccd2``
(reference/regenerated/large_ccd2: the large set's path with two 1000-beet piles per CCD run,
NOTES.md "two piles per CCD run"); ``large-ccd10`` (reference/regenerated/large_ccd10, ten piles
per CCD run, declared 2026-12-22 and running over several sessions: absent until its Table 7 is
written, NOTES.md "ten piles per CCD run").  The large sets' re-simulations take about 7 minutes of
one core each and run under ``-m slow``."""

import json

import numpy as np
import pytest

from beetdem.calibrate import beet_beet as bb
from beetdem.experiments.repose import repose_params, run_repose, with_beet_beet
from beetdem.materials import Interaction
from beetdem.reference import load_table, reference_dir
from beetdem.stats import fit_quadratic_surface, relative_error_pct
from beetdem.tolerance_report import evaluate_check, load_checks

pytestmark = pytest.mark.paper

BEET_BEET_CHECKS = ("table5_best_group_near_measured", "table8_model_significant",
                    "table8_lack_of_fit_not_significant", "repose_optimum_reproduces_measured",
                    "repose_optimum_first_three_runs",
                    "repose_iso_recommended_reproduces_measured", "unloading_validation",
                    "unloading_validation_recommended")


SETS = {"full": "regenerated", "large": "regenerated/large", "large-ccd2": "regenerated/large_ccd2",
        "large-ccd10": "regenerated/large_ccd10"}
"""Committed set -> folder under reference/ (a set whose table7.csv is absent is not committed yet)."""
COMMITTED = [name for name, kind in SETS.items()
             if (reference_dir("regenerated").parent / kind / "table7.csv").is_file()]


@pytest.fixture(params=COMMITTED, scope="module")
def kind(request):
    return SETS[request.param]


VERIFICATION_TABLES = ("beet_beet_optimum", "beet_beet_validation")
"""Written by the last stage (verification and unloading runs); a set committed after its
CCD stage alone (the large set until 2026-12-21, NOTES.md) lacks them until that stage is run."""


def _needs(kind, *names):
    """Skip, saying so, when a table of ``names`` has not been regenerated for this set yet
    (only the verification stage's tables may be absent; the full set has them all)."""
    absent = [n for n in names if not (reference_dir(kind) / f"{n}.csv").is_file()]
    assert set(absent) <= set(VERIFICATION_TABLES) and not (absent and kind == SETS["full"]), absent
    if absent:
        pytest.skip(f"{', '.join(absent)} of {kind}: its verification stage is not committed yet")


def _verification_tables(kind) -> tuple:
    """The verification stage's tables to check in this set: all of them in the full set
    (absent ones then fail), those committed in the large set."""
    return tuple(n for n in VERIFICATION_TABLES
                 if kind == SETS["full"] or (reference_dir(kind) / f"{n}.csv").is_file())


def _meta(name, kind="regenerated"):
    return json.loads((reference_dir(kind) / f"{name}.meta.json").read_text())


@pytest.fixture(scope="module")
def t7(kind):
    return load_table(kind, "table7")


def test_every_table_names_its_generator_date_commit_and_fidelity(kind):
    names = ("table5", "table6", "table7", "table8") + _verification_tables(kind)
    for name in names:
        meta = _meta(name, kind)
        assert meta["generator"] and meta["date_utc"] and len(meta["git"]["commit"]) == 40
        frame = load_table(kind, name)
        assert set(frame.fidelity) == {meta["fidelity"]}


def test_table5_errors_are_eq5_of_the_simulated_angles(kind):
    t5 = load_table(kind, "table5")
    assert [g for g in t5.group if not g[1:]] == list("abcdefg")
    assert t5.extension.to_numpy().tolist() == [bool(g[1:]) for g in t5.group]
    assert np.allclose(t5.relative_error_pct, relative_error_pct(t5.simulated_angle_deg, 31.41), atol=5e-4)  # 6 printed digits
    assert t5.is_best.sum() == 1
    best = int(np.flatnonzero(t5.is_best)[0])
    assert 0 < best < len(t5) - 1          # the centre has a neighbour on each side
    bracketed = t5.simulated_angle_deg.min() < 31.41 < t5.simulated_angle_deg.max()
    assert set(t5.bracketed) == {bracketed}
    if not bracketed:                      # then the path must say why it stopped
        assert set(t5.stop_reason.fillna("")) != {""}


def test_table5_path_brackets_the_measured_angle(kind):
    t5 = load_table(kind, "table5")
    assert t5.simulated_angle_deg.min() < 31.41 < t5.simulated_angle_deg.max()


def test_table6_levels_are_the_best_group_and_its_neighbours(kind):
    t5, t6 = load_table(kind, "table5"), load_table(kind, "table6")
    best = int(np.flatnonzero(t5.is_best)[0])
    for level, row in ((-1, best - 1), (0, best), (1, best + 1)):
        got = t6.loc[np.isclose(t6.coded_level, level), list(bb.FACTORS)].to_numpy()[0]
        assert np.allclose(got, t5.loc[row, list(bb.FACTORS)].to_numpy(float), atol=1e-6)


def test_table7_is_the_23_run_rotatable_ccd_with_a_seed_per_centre_replicate(t7):
    assert len(t7) == 23
    centre = t7[(t7.A_coded == 0) & (t7.B_coded == 0) & (t7.C_coded == 0)]
    assert len(centre) == 9 and centre.seed.nunique() == 9
    assert np.allclose(np.abs(t7.loc[8:13, ["A_coded", "B_coded", "C_coded"]].to_numpy()).max(axis=1), 1.68179, atol=1e-4)
    assert np.allclose(t7.relative_error_Y_pct, relative_error_pct(t7.simulated_angle_deg, 31.41), atol=5e-4)  # 6 printed digits


def test_table8_is_the_anova_of_eq9_fitted_to_table7(kind, t7):
    t8 = load_table(kind, "table8").set_index("source")
    surf = fit_quadratic_surface(t7[["A_coded", "B_coded", "C_coded"]].to_numpy(), t7.relative_error_Y_pct, ("A", "B", "C"))
    ss_res = float(surf.result.ssr)
    assert t8.loc["Residual", "sum_of_squares"] == pytest.approx(ss_res, rel=1e-3)
    assert t8.loc["Residual", "df"] == 13 and t8.loc["Lack of fit", "df"] == 5 and t8.loc["Pure error", "df"] == 8
    assert t8.loc["Total", "sum_of_squares"] == pytest.approx(np.sum((surf.response - surf.response.mean()) ** 2), rel=1e-3)


def test_the_committed_power_table_is_derived_from_the_committed_table7(kind, t7):
    from beetdem.calibrate.beet_beet_tables import power_frame

    committed = load_table(kind, "beet_beet_power").set_index("model")
    fresh = power_frame(t7, bb.measured_angles()[0]).set_index("model")
    for model in ("Y_pct", "angle_deg"):
        for column in ("model_p_value", "ss_signal_estimate", "power_with_piles_used"):
            assert committed.loc[model, column] == pytest.approx(fresh.loc[model, column], rel=1e-4), (model, column)
        needed = fresh.loc[model, "piles_per_run_needed"]
        assert (np.isnan(needed) and np.isnan(committed.loc[model, "piles_per_run_needed"])) or \
            committed.loc[model, "piles_per_run_needed"] == needed
    assert set(committed.piles_per_run) == set(t7.piles)


KNOWN_FAILURES = {"full": {   # full fidelity (250 beets, 0.45 m, 50 mm/s, 3 piles per run, window in root diameters), `beetdem reproduce --full` 00:01-00:32 UTC 2026-12-14
    "table8_model_significant": "full fidelity, 3 piles per run: Model F = 0.54, p = 0.82 - the piles' spread "
                                "(pure-error mean square 21.6, a pile sd of 2-9 deg at 250 beets in the window "
                                "in root diameters) swamps what e, mu_s and mu_r do inside the box around a-1 "
                                "(0.35, 0.55, 0.04); NOTES.md, beet_beet_power.csv",
    "repose_optimum_reproduces_measured": "Eq. 10 optimum (0.266, 0.634, 0.057) on the box's edge, predicted Y "
                                          "-6.7 % (a negative error: the model is not valid there): "
                                          "35.45 +- 2.70 deg over 6 runs (12.86 %)",
    "repose_optimum_first_three_runs": "first three runs at the Eq. 10 optimum: 37.52 deg (19.46 %)",
    "repose_iso_recommended_reproduces_measured": "recommended iso point (0.325, 0.544, 0.033): 32.89 +- 3.00 deg "
                                                  "over 6 runs (4.72 %)",
    "unloading_validation": "the 1000-beet unloading design (third study, U4) forms a dome, not a converged "
                            "cone: 17.70 deg at the Eq. 10 optimum, 44.3 % below 31.76; its angle still rises "
                            "with the number of beets (NOTES.md, test_unloading_study.py)",
    "unloading_validation_recommended": "as unloading_validation: 16.97 deg, 46.6 %, at the recommended set",
}, "large": {   # one 1000-beet pile per run, `beetdem reproduce --large` 04:03-06:06 UTC 2026-12-14; verification and unloading 22:51-23:24 UTC 2026-12-21 (NOTES.md)
    "table8_model_significant": "large fidelity, 1 pile per run: Model F = 3.48, p = 0.021 (full: 0.82) - "
                                "resolved at 5 %, not at the acceptance's 1 %; the nine centre piles spread "
                                "1.39 deg (pure-error mean square 6.26 in Y); beet_beet_power.csv: 2 piles "
                                "per run for 80 % power",
    "repose_iso_recommended_reproduces_measured": "recommended iso point (0.356, 0.538, 0.037): 33.29, 35.52, "
                                                  "33.22 deg, mean 34.01 +- 1.31 (8.28 %); the angle surface "
                                                  "(p = 0.10) predicts 31.45 there",
    "unloading_validation": "the 1000-beet unloading design forms a dome, not a converged cone (as in the full "
                            "set): 15.94, 15.41, 14.43 deg, mean 15.26 at the Eq. 10 optimum, 52.0 % below 31.76",
    "unloading_validation_recommended": "as unloading_validation: 14.01 deg, 55.9 %, at the recommended set",
}, "large-ccd2": {   # two 1000-beet piles per CCD run, `beetdem reproduce --large --ccd-piles 2`, declared 2026-12-21 21:40 UTC; finished 01:19 UTC 2026-12-22 (NOTES.md)
    "table8_model_significant": "two piles per CCD run: Model F = 1.15, p = 0.40 (one pile: 0.021) - the 23 "
                                "pairs give a pile sd of 1.59 deg (the large set's nine centre piles: 1.39); "
                                "eight of the nine centre means lie above 31.41 deg, so the absolute error no "
                                "longer folds there and its pure-error mean square doubles (6.26 -> 13.05); "
                                "beet_beet_power.csv: no number of piles gives the Y model 80 % power",
    "repose_iso_recommended_reproduces_measured": "recommended iso point (0.351, 0.532, 0.031): 33.63, 29.63, "
                                                  "32.30 deg, mean 31.85, sd 2.04 (1.41 %); the angle surface "
                                                  "(p = 0.12) predicts 31.37 there",
    "unloading_validation": "the 1000-beet unloading design forms a dome, not a converged cone (as in the full "
                            "and large sets): 15.73, 18.26, 14.22 deg, mean 16.07 at the Eq. 10 optimum, "
                            "49.4 % below 31.76",
    "unloading_validation_recommended": "as unloading_validation: 14.93 deg, 53.0 %, at the recommended set",
}}
"""Committed set -> claim -> why it fails (a strict xfail: it must fail, and for that reason)."""


@pytest.mark.parametrize("name", BEET_BEET_CHECKS)
def test_beet_beet_claims_hold_under_reference_tolerances(request, kind, name):
    known = KNOWN_FAILURES.get(next(k for k, v in SETS.items() if v == kind), {})
    if name in known:
        request.applymarker(pytest.mark.xfail(strict=True, reason=known[name]))
    check = next(c for c in load_checks() if c["name"] == name)
    _needs(kind, check["regenerated"])
    rows = evaluate_check(check, reference_dir(kind))
    assert rows and all(r.status != "missing" for r in rows), rows
    failed = [r for r in rows if r.status != "pass"]
    assert not failed, f"{name}: {failed}"


def _steel(kind):
    s = _meta("table7", kind)["beet_steel"]
    return Interaction(s["restitution"], s["static_friction"], s["rolling_friction"])


RESIMULATED = [pytest.param(SETS[name], id=name, marks=[pytest.mark.slow] if name.startswith("large") else [])
               for name in COMMITTED]


@pytest.mark.parametrize("kind", RESIMULATED)
def test_a_committed_centre_point_is_reproduced_by_the_current_code(kind):
    """The last pile of the first centre run (in the two-pile set the new pile; its first
    pile is the large set's, re-simulated there), through the pipeline's step fallback, which
    must land on the recorded time step."""
    t7 = load_table(kind, "table7")
    meta = _meta("table7", kind)
    run = t7[(t7.A_coded == 0) & (t7.B_coded == 0) & (t7.C_coded == 0)].iloc[0]
    seeds = [int(s) for s in str(run.seeds).split(";")]
    assert seeds == bb.pile_seeds(int(run.seed), len(seeds))
    p = with_beet_beet(repose_params(meta["fidelity"], beet_steel=_steel(kind)), run.restitution,
                       run.static_friction, run.rolling_friction, seed=seeds[-1])
    last_pile = float(str(run.pile_angles_deg).split(";")[-1])
    result, used = bb.with_step_fallback(run_repose, p)
    assert used.dt_fraction == pytest.approx(float(str(run.pile_dt_fractions).split(";")[-1]))
    assert result.angle_deg == pytest.approx(last_pile, abs=2e-3)


def test_every_run_of_tables_5_and_7_is_the_mean_of_its_recorded_piles(kind, t7):
    t5 = load_table(kind, "table5")
    meta = _meta("table7", kind)
    path_piles = bb.PILES_PER_POINT[meta["fidelity"]]
    ccd_piles = meta["settings"].get("ccd_piles") or path_piles   # --ccd-piles, if the set used it
    for table, piles in ((t5, path_piles), (t7, ccd_piles)):
        assert set(table.piles) == {piles}
        for _, row in table.iterrows():
            angles = [float(a) for a in str(row.pile_angles_deg).split(";")]
            seeds = [int(s) for s in str(row.seeds).split(";")]
            assert len(angles) == len(seeds) == piles and seeds == bb.pile_seeds(int(row.seed), piles)
            assert row.simulated_angle_deg == pytest.approx(np.mean(angles), abs=1e-4)


@pytest.mark.parametrize("kind", RESIMULATED)
def test_a_committed_verification_run_is_reproduced_by_the_current_code(kind):
    _needs(kind, "beet_beet_optimum")
    opt = load_table(kind, "beet_beet_optimum")
    run = opt[opt.set == "eq10_optimum"].iloc[0]
    p = with_beet_beet(repose_params(_meta("beet_beet_optimum", kind)["fidelity"], beet_steel=_steel(kind)),
                       run.restitution, run.static_friction, run.rolling_friction, seed=int(run.seed))
    assert run_repose(p).angle_deg == pytest.approx(run.simulated_angle_deg, abs=2e-3)



def test_the_beet_beet_tables_were_made_with_the_committed_beet_steel_calibration(kind):
    """The chain of the paper: beet–beet runs take beetdem's calibrated beet–steel values
    (reference/regenerated/calibrated_beet_steel.csv) as their fixed input."""
    cal = load_table("regenerated", "calibrated_beet_steel").iloc[0]
    for name in ("table5", "table7") + _verification_tables(kind):
        used = _meta(name, kind)["beet_steel"]
        for key in ("restitution", "static_friction", "rolling_friction"):
            assert used[key] == pytest.approx(float(cal[key]), rel=1e-12), (name, key)


def test_the_power_summary_states_each_models_power_and_the_piles_it_needs(kind):
    from beetdem.calibrate.beet_beet_tables import format_power

    text = format_power(reference_dir(kind))
    for _, r in load_table(kind, "beet_beet_power").iterrows():
        line = next(ln for ln in text.splitlines() if f"the {r.model} model" in ln)
        assert f": {r.power_with_piles_used:.2f};" in line
        assert f"{int(r.piles_per_run_needed)} piles per run" in line if not np.isnan(r.piles_per_run_needed) \
            else "no replicate count" in line
