"""Each run of Tables 5 and 7 is the mean of several piles at full fidelity
(beetdem/calibrate/beet_beet.py, PILES_PER_POINT; NOTES.md): the averaging, the seeds
and the columns that record the piles, on fake pile runs."""

import numpy as np
import pytest

from beetdem.calibrate import beet_beet as bb
from beetdem.experiments.repose import repose_params
from tests.paper.reproduce_helpers import fake_angle

pytestmark = pytest.mark.paper


def _fake_run(plist, label):
    return [bb.AngleRun(angle_deg=fake_angle(p), std_deg=1.0 + 0.1 * k, flank_angles_deg=(),
                        wall_seconds=0.0, phases=(), retained_beets=k % 2)
            for k, p in enumerate(plist)]


def test_full_fidelity_averages_three_piles_and_quick_and_large_one():
    assert bb.PILES_PER_POINT == {"quick": 1, "full": 3, "large": 1}


def test_pile_zero_keeps_the_runs_seed_and_the_others_are_distinct():
    assert bb.pile_seeds(1005, 3) == [1005, 11005, 21005]
    families = [bb.pile_seeds(s, 3) for s in [*range(96, 111), *range(1001, 1024), *range(2001, 2007)]]
    flat = [s for f in families for s in f]
    assert len(flat) == len(set(flat))
    with pytest.raises(ValueError, match="at least one pile"):
        bb.pile_seeds(1, 0)


def test_a_runs_angle_is_the_mean_of_its_piles():
    base = repose_params("quick")
    xs = [(0.534, 0.728, 0.08), (0.6, 0.8, 0.09)]
    points = bb.run_points(base, xs, [1001, 1002], 3, _fake_run, "test")
    for x, s0, pt in zip(xs, (1001, 1002), points):
        angles = [fake_angle(bb._param(base, x, sd)) for sd in bb.pile_seeds(s0, 3)]
        assert [p.angle_deg for p in pt.piles] == angles
        assert pt.angle_deg == pytest.approx(np.mean(angles), rel=1e-15)
        assert pt.pile_sd_deg == pytest.approx(np.std(angles, ddof=1), rel=1e-12)
    one = bb.run_points(base, xs[:1], [1001], 1, _fake_run, "test")[0]
    assert np.isnan(one.pile_sd_deg) and one.angle_deg == fake_angle(bb._param(base, xs[0], 1001))


def test_table7_records_every_pile_and_fits_the_means():
    base = repose_params("quick")
    levels = bb.steepest_ascent(base, _fake_run, 31.41, piles=3)[1]
    t7 = bb.ccd_table(base, levels, _fake_run, 31.41, piles=3)
    assert len(t7) == 23 and set(t7.piles) == {3}
    for _, row in t7.iterrows():
        seeds = [int(s) for s in row.seeds.split(";")]
        angles = [float(a) for a in row.pile_angles_deg.split(";")]
        assert seeds[0] == row.seed and len(set(seeds)) == 3
        assert row.simulated_angle_deg == pytest.approx(np.mean(angles), abs=1e-4)   # 4 printed decimals
    assert np.allclose(t7.relative_error_Y_pct,
                       bb.relative_error_pct(t7.simulated_angle_deg.to_numpy(), 31.41))
