"""The stable inclined region in root diameters: an apron of rolled-out roots one root high
lies around a small pile; a window in fractions of the pile's height reaches into it, a window
that starts 1.5 root diameters above the floor does not (reference/paper/NOTES.md, "Why the
angle grows with the pile").

Tolerances as in ``test_repose_measurement.py`` (derived, not tuned), over the narrower
window the lengths leave.
"""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from beetdem import cli
from beetdem.experiments.common import (APEX_DIAMETERS, TOE_DIAMETERS, root_diameter,
                                        stable_flank_lengths)
from beetdem.experiments.repose import ReposeParams
from beetdem.experiments.unloading import UnloadingParams
from beetdem.geometry import representative_beet_template
from beetdem.materials import BEET
from beetdem.measure import angle_of_repose_from_image, angle_of_repose_from_spheres
from beetdem.measure.profile import stable_window
from beetdem.measure.synthetic import cone_of_spheres, pile_mask, pile_photo

pytestmark = pytest.mark.physics

PILE_PX = 250.0
ROOT_PX = 55.0          # a one-root apron 22 % of the pile's height: a 250-beet lifted pile
ANGLE_DEG = 32.0


def image_tolerance_deg(angle_deg, window_px, band_px):
    """Worst-case angle error for boundary points within ``band_px`` over ``window_px`` rows."""
    return float(np.degrees(1.5 * band_px * np.sin(np.radians(angle_deg)) ** 2 / window_px))


def pile_with_apron(shape=(400, 2000), floor_row=None):
    """A 32° triangle ``PILE_PX`` high with a flat apron ``ROOT_PX`` high and 350 px wide on
    each side of its base."""
    mask = pile_mask(shape, np.radians(ANGLE_DEG), height=PILE_PX, floor_row=floor_row)
    floor = shape[0] if floor_row is None else floor_row
    base = 2.0 * PILE_PX / np.tan(np.radians(ANGLE_DEG))
    left = 0.5 * (shape[1] - base)
    u = np.arange(shape[1]) + 0.5
    z = floor - (np.arange(shape[0]) + 0.5)
    apron = ((u > left - 350) & (u < left + base + 350))[None, :] & (z >= 0)[:, None] \
        & (z <= ROOT_PX)[:, None]
    return mask | apron


def test_stable_window_is_the_narrower_of_the_fractions_and_the_lengths():
    assert stable_window(100.0, 0.15, 0.85, 30.0, 5.0) == pytest.approx((0.30, 0.85))
    assert stable_window(100.0, 0.15, 0.85, 5.0, 30.0) == pytest.approx((0.15, 0.70))
    assert stable_window(100.0, 0.15, 0.85) == pytest.approx((0.15, 0.85))


def test_a_pile_too_low_for_its_window_is_refused_with_a_clear_error():
    with pytest.raises(ValueError, match="too low for its stable inclined region"):
        stable_window(100.0, 0.15, 0.85, 60.0, 45.0)
    with pytest.raises(ValueError, match=">= 0"):
        stable_window(100.0, 0.15, 0.85, -1.0, 0.0)


def test_a_one_root_apron_flattens_the_fraction_window():
    """The levels below the apron's top are first crossed at the apron's outer edge."""
    result = angle_of_repose_from_image(pile_with_apron())
    assert result.mean_deg < ANGLE_DEG - 5.0


def test_the_window_in_root_diameters_reads_the_flank_above_the_apron():
    result = angle_of_repose_from_image(pile_with_apron(), toe_height=TOE_DIAMETERS * ROOT_PX,
                                        apex_depth=APEX_DIAMETERS * ROOT_PX)
    window = PILE_PX - (TOE_DIAMETERS + APEX_DIAMETERS) * ROOT_PX
    tol = image_tolerance_deg(ANGLE_DEG, window, band_px=1.0)
    assert result.left_deg == pytest.approx(ANGLE_DEG, abs=tol)
    assert result.right_deg == pytest.approx(ANGLE_DEG, abs=tol)
    assert result.measurement.low_fraction == pytest.approx(TOE_DIAMETERS * ROOT_PX / PILE_PX,
                                                            abs=0.01)


def test_a_pile_of_spheres_with_an_apron_is_read_above_the_apron():
    """A 31.41° cone of spheres, 0.55 m high, ringed by one layer of 60 mm spheres lying on
    the floor out to 0.5 m beyond its toe: the fraction window reads it low, the window in
    root diameters (root 0.12 m) within one mean radius over its slant length."""
    angle = np.radians(31.41)
    height = 0.55
    c, r = cone_of_spheres(angle, height, 0.02, 0.05, candidates=40000, seed=3)
    base = height / np.tan(angle)
    ring_c, ring_r = [], []
    for rho in np.arange(base + 0.06, base + 0.5, 0.12):
        n = int(2 * np.pi * rho / 0.125)
        for k in range(n):
            phi = 2 * np.pi * k / n
            ring_c.append((rho * np.cos(phi), rho * np.sin(phi), 0.06))
            ring_r.append(0.06)
    centres = np.vstack([c, np.asarray(ring_c)])
    radii = np.concatenate([r, np.asarray(ring_r)])
    plain = angle_of_repose_from_spheres(centres, radii, azimuths=4)
    assert plain.mean_deg < 31.41 - 3.0
    root = 0.12
    read = angle_of_repose_from_spheres(centres, radii, azimuths=4, toe_height=TOE_DIAMETERS * root,
                                        apex_depth=APEX_DIAMETERS * root)
    slant = (height - (TOE_DIAMETERS + APEX_DIAMETERS) * root)
    tol = float(np.degrees(float(r.mean()) * np.sin(angle) / slant))
    assert read.mean_deg == pytest.approx(31.41, abs=tol + 0.5)   # + the cone's own offset
    assert read.toe_height == pytest.approx(TOE_DIAMETERS * root)


def test_the_experiments_window_is_in_equivalent_volume_root_diameters():
    """1.5 and 1 diameters of the representative beet (d = (6 m / (π ρ))^(1/3), 123 mm)."""
    t = representative_beet_template()
    d = root_diameter(t, BEET.density)
    assert d == pytest.approx((6 * t.mass / (np.pi * BEET.density)) ** (1 / 3))
    assert 0.10 < d < 0.15
    assert stable_flank_lengths(t, BEET.density, 1.5, 1.0) == pytest.approx((1.5 * d, d))
    assert ReposeParams().toe_diameters == UnloadingParams().toe_diameters == TOE_DIAMETERS
    assert ReposeParams().apex_diameters == UnloadingParams().apex_diameters == APEX_DIAMETERS


@pytest.mark.parametrize("cls", [ReposeParams, UnloadingParams])
def test_a_negative_window_length_is_refused(cls):
    with pytest.raises(ValueError, match="toe_diameters"):
        cls(toe_diameters=-0.5)


def test_cli_root_px_reads_the_flank_above_the_apron(tmp_path, capsys):
    import json

    floor_row = 330
    mask = pile_with_apron((420, 2000), floor_row=floor_row)
    grey = pile_photo(mask, pile=0.2, background=0.6, floor=0.4, floor_row=floor_row,
                      noise=0.05, blur=1.0, seed=0)
    path = tmp_path / "apron.png"
    Image.fromarray(grey).save(path)
    assert cli.main(["repose-angle", str(path), "--json"]) == 0
    plain = json.loads(capsys.readouterr().out)
    assert cli.main(["repose-angle", str(path), "--json", "--root-px", str(ROOT_PX)]) == 0
    read = json.loads(capsys.readouterr().out)
    window = PILE_PX - (TOE_DIAMETERS + APEX_DIAMETERS) * ROOT_PX
    tol = image_tolerance_deg(ANGLE_DEG, window, band_px=2.0)
    assert plain["mean_deg"] < ANGLE_DEG - 5.0
    assert read["mean_deg"] == pytest.approx(ANGLE_DEG, abs=tol)
    assert read["window_pct"][0] > plain["window_pct"][0]
    assert cli.main(["repose-angle", str(path), "--root-px", "0"]) == 2
