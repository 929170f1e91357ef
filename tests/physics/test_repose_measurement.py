"""Angle-of-repose measurement on side views (the paper's section 3.4.1, Fig. 9).

Every input here has a known angle: synthetic binary piles, synthetic
photographs (noise, blur, uneven lighting, a floor in view, either polarity)
and random packings of spheres under a cone.  Tolerances are derived, not
tuned:

* Images.  If every boundary point lies within +-w/2 pixels of the true edge,
  the least-squares slope of ``u = a + c y`` over a vertical run ``Y`` can be
  off by at most ``1.5 w / Y`` (the worst case puts the lower half of the run
  at one side of the band and the upper half at the other), and
  ``theta = arctan(1/c)`` by ``1.5 w sin^2(theta) / Y``.  ``w = 1`` for a
  point-sampled mask (half a pixel of sampling either way), ``w = 2`` for a
  blurred, noisy photograph (a further half pixel of threshold shift).
* Sphere piles.  The silhouette of spheres packed under a cone is the cone's
  triangle eroded by a rough layer about one sphere radius deep; the layer is
  not equally deep along the flank (fewer spheres graze the line of sight near
  the narrow apex), so the fitted flank may tilt by about one mean radius over
  the slant length of the fit window: ``tol = r_mean sin(theta) / ((f_hi -
  f_lo) H)``.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image

from beetdem import cli
from beetdem.measure import angle_of_repose_from_image, angle_of_repose_from_spheres
from beetdem.measure.photo import otsu_threshold
from beetdem.measure.profile import DEFAULT_HIGH_FRACTION, DEFAULT_LOW_FRACTION, measure_profile
from beetdem.measure.silhouette import render_silhouette
from beetdem.measure.synthetic import cone_of_spheres, pile_mask, pile_photo

pytestmark = pytest.mark.physics

WINDOW = DEFAULT_HIGH_FRACTION - DEFAULT_LOW_FRACTION
HEIGHT_PX = 250.0
ANGLES_DEG = (25.0, 31.41, 40.0)  # 31.41 deg: the paper's measured pile (section 3.4.1)


def image_tolerance_deg(angle_deg: float, height_px: float, band_px: float) -> float:
    """Worst-case angle error (deg) for boundary points within a band of ``band_px`` pixels."""
    return float(np.degrees(1.5 * band_px * np.sin(np.radians(angle_deg)) ** 2 / (WINDOW * height_px)))


def sphere_tolerance_deg(angle_deg: float, height_m: float, r_mean_m: float) -> float:
    """One mean sphere radius of tilt over the fit window's slant length (deg)."""
    return float(np.degrees(r_mean_m * np.sin(np.radians(angle_deg)) / (WINDOW * height_m)))


def naive_window_angles(mask: np.ndarray, floor_line: float) -> tuple[float, float]:
    """The naive measurement that fooled the Yade run: every boundary column within
    15-85 % of the image's highest point, no component filtering, h fitted on u."""
    cols = np.flatnonzero(mask.any(axis=0))
    h = floor_line - np.argmax(mask[:, cols], axis=0)
    apex = cols[np.argmax(h)]
    chosen = (h >= 0.15 * h.max()) & (h <= 0.85 * h.max())
    out = []
    for side in (cols < apex, cols > apex):
        slope = np.polyfit(cols[chosen & side] + 0.5, h[chosen & side], 1)[0]
        out.append(float(np.degrees(np.arctan(abs(slope)))))
    return out[0], out[1]


def add_root(mask: np.ndarray, centre_u: float, radius: float, floor_line: float) -> None:
    """Draw a root lying on the floor: a disc of ``radius`` pixels touching the floor line."""
    u = np.arange(mask.shape[1]) + 0.5
    z = floor_line - (np.arange(mask.shape[0]) + 0.5)
    mask |= (u[None, :] - centre_u) ** 2 + (z[:, None] - radius) ** 2 <= radius**2


def toes(shape, angle_deg: float, height: float) -> tuple[float, float]:
    base = 2.0 * height / np.tan(np.radians(angle_deg))
    left = 0.5 * (shape[1] - base)
    return left, left + base


# --- binary images ------------------------------------------------------------------------------

@pytest.mark.parametrize("top_width", [0.0, 150.0], ids=["triangle", "trapezoid"])
@pytest.mark.parametrize("angle_deg", ANGLES_DEG)
def test_binary_pile_image_gives_its_angle_on_both_flanks(angle_deg, top_width):
    mask = pile_mask((340, 1500), np.radians(angle_deg), height=HEIGHT_PX, top_width=top_width)
    result = angle_of_repose_from_image(mask)
    tol = image_tolerance_deg(angle_deg, HEIGHT_PX, band_px=1.0)
    assert result.left_deg == pytest.approx(angle_deg, abs=tol)
    assert result.right_deg == pytest.approx(angle_deg, abs=tol)
    assert result.left.n_points >= WINDOW * HEIGHT_PX - 1
    assert result.left.r_squared > 0.999


def test_asymmetric_pile_gives_distinct_left_and_right_angles():
    mask = pile_mask((340, 1500), np.radians(25.0), np.radians(40.0), height=HEIGHT_PX)
    result = angle_of_repose_from_image(mask)
    assert result.left_deg == pytest.approx(25.0, abs=image_tolerance_deg(25.0, HEIGHT_PX, 1.0))
    assert result.right_deg == pytest.approx(40.0, abs=image_tolerance_deg(40.0, HEIGHT_PX, 1.0))


# --- synthetic photographs ----------------------------------------------------------------------

SCENES = {
    # name: (pile, background, floor) reflectances; the floor band fills the rows below the pile.
    # Chosen so that the brightest pixel under the x4 lighting stays below saturation.
    "dark-pile-grey-floor": (0.2, 0.6, 0.4),
    "dark-pile-dark-floor": (0.2, 0.6, 0.25),
    "light-pile-grey-floor": (0.6, 0.15, 0.35),
    "light-pile-light-floor": (0.6, 0.15, 0.6),
}
LIGHTING = {  # (gx, gy) of pile_photo: x4 means the light varies from 0.4 to 1.6 across the frame
    "even": (0.0, 0.0),
    "left-to-right x4": (1.2, 0.0),
    "top-to-bottom x4": (0.0, 1.2),
    "right-to-left x4 and top-to-bottom": (-1.2, 0.5),
}


def photo(angle_deg, scene, lighting, right_deg=None, seed=0):
    floor_row = 300
    mask = pile_mask((400, 1400), np.radians(angle_deg),
                     None if right_deg is None else np.radians(right_deg),
                     height=HEIGHT_PX, floor_row=floor_row)
    pile, background, floor = SCENES[scene]
    return pile_photo(mask, pile=pile, background=background, floor=floor, floor_row=floor_row,
                      gradient=LIGHTING[lighting], noise=0.05, blur=1.0, seed=seed)


@pytest.mark.parametrize("lighting", list(LIGHTING))
@pytest.mark.parametrize("scene", list(SCENES))
@pytest.mark.parametrize("angle_deg", ANGLES_DEG)
def test_photo_with_noise_floor_and_uneven_lighting_gives_its_angle(angle_deg, scene, lighting):
    result = angle_of_repose_from_image(photo(angle_deg, scene, lighting))
    tol = image_tolerance_deg(angle_deg, HEIGHT_PX, band_px=2.0)
    assert result.left_deg == pytest.approx(angle_deg, abs=tol)
    assert result.right_deg == pytest.approx(angle_deg, abs=tol)
    assert result.segmentation.polarity == scene.split("-")[0]


def test_uneven_lighting_defeats_a_global_threshold_but_not_the_correction():
    """The lighting case above is a real test: one Otsu threshold on the raw image loses the pile."""
    img = photo(31.41, "dark-pile-grey-floor", "left-to-right x4") / 255.0
    raw = img < otsu_threshold(img)
    try:
        m = measure_profile(raw)
        raw_error = max(abs(m.left.angle_deg - 31.41), abs(m.right.angle_deg - 31.41))
    except ValueError:
        raw_error = np.inf
    assert raw_error > 5.0
    corrected = angle_of_repose_from_image(photo(31.41, "dark-pile-grey-floor", "left-to-right x4"))
    assert corrected.mean_deg == pytest.approx(31.41, abs=image_tolerance_deg(31.41, HEIGHT_PX, 2.0))


def test_asymmetric_photo_gives_distinct_left_and_right_angles():
    img = photo(25.0, "dark-pile-grey-floor", "left-to-right x4", right_deg=40.0)
    result = angle_of_repose_from_image(img)
    assert result.left_deg == pytest.approx(25.0, abs=image_tolerance_deg(25.0, HEIGHT_PX, 2.0))
    assert result.right_deg == pytest.approx(40.0, abs=image_tolerance_deg(40.0, HEIGHT_PX, 2.0))


# --- stray roots at the toe (the Yade failure mode) ---------------------------------------------

def stray_root_mask():
    shape = (340, 2200)
    mask = pile_mask(shape, np.radians(32.0), height=HEIGHT_PX)
    left, right = toes(shape, 32.0, HEIGHT_PX)
    root = 0.12 * HEIGHT_PX  # a lying root: a quarter of the pile's height tall
    for u in (left - 200.0, left - 480.0, right + 300.0):
        add_root(mask, u, root, shape[0])
    return mask


def test_naive_height_window_is_fooled_by_stray_roots_at_the_toe():
    """Reproduces the failure seen in Yade: a 15-85 % window over all columns reads ~9 deg for 32 deg."""
    mask = stray_root_mask()
    left, right = naive_window_angles(mask, mask.shape[0])
    assert max(left, right) < 15.0


def test_detached_stray_roots_at_the_toe_do_not_change_the_angle():
    result = angle_of_repose_from_image(stray_root_mask())
    tol = image_tolerance_deg(32.0, HEIGHT_PX, band_px=1.0)
    assert result.left_deg == pytest.approx(32.0, abs=tol)
    assert result.right_deg == pytest.approx(32.0, abs=tol)


def test_roots_touching_the_toe_do_not_change_the_angle():
    shape = (340, 1800)
    mask = pile_mask(shape, np.radians(32.0), height=HEIGHT_PX)
    left, right = toes(shape, 32.0, HEIGHT_PX)
    # roots 22 % and 24 % of the pile's height tall, lying in front of the toes in the view
    add_root(mask, left + 10.0, 0.11 * HEIGHT_PX, shape[0])
    add_root(mask, right - 5.0, 0.12 * HEIGHT_PX, shape[0])
    from scipy import ndimage

    assert ndimage.label(mask, structure=np.ones((3, 3)))[1] == 1  # the roots join the pile's component
    assert max(naive_window_angles(mask, shape[0])) < 28.0  # the naive window is fooled here too
    result = angle_of_repose_from_image(mask)
    tol = image_tolerance_deg(32.0, HEIGHT_PX, band_px=1.0)
    assert result.left_deg == pytest.approx(32.0, abs=tol)
    assert result.right_deg == pytest.approx(32.0, abs=tol)


def test_an_object_apart_from_the_pile_taller_than_it_is_ignored():
    """Only the largest component standing on the floor is the pile (a post beside it is not)."""
    shape = (340, 1800)
    mask = pile_mask(shape, np.radians(32.0), height=HEIGHT_PX)
    left, _ = toes(shape, 32.0, HEIGHT_PX)
    mask[10:, int(left) - 120:int(left) - 100] = True  # a post 330 px tall, 100 px left of the toe
    result = angle_of_repose_from_image(mask)
    assert result.measurement.apex_height == pytest.approx(HEIGHT_PX, abs=1.0)
    tol = image_tolerance_deg(32.0, HEIGHT_PX, band_px=1.0)
    assert result.left_deg == pytest.approx(32.0, abs=tol)
    assert result.right_deg == pytest.approx(32.0, abs=tol)


# --- piles of spheres ---------------------------------------------------------------------------

CONE_HEIGHT = 0.5  # m
SPHERE_SIZES = {
    # name: (r_min, r_max, candidates); "beet" spans the paper's element radii, 20-56 mm (2.1.2)
    "beet-elements": (0.020, 0.056, 40000),
    "fine": (0.010, 0.025, 60000),
}


@pytest.fixture(scope="module", params=list(SPHERE_SIZES))
def sphere_cone(request):
    r_min, r_max, n = SPHERE_SIZES[request.param]
    centres, radii = cone_of_spheres(np.radians(31.41), CONE_HEIGHT, r_min, r_max, candidates=n, seed=3)
    return centres, radii


def test_silhouette_of_one_sphere_is_a_disc_of_its_radius():
    pixel = 0.002
    sil = render_silhouette([[0.3, -0.2, 0.1]], [0.1], azimuth=0.0, pixel=pixel)
    area = sil.mask.sum() * pixel**2
    assert area == pytest.approx(np.pi * 0.1**2, rel=2 * pixel / 0.1)  # perimeter/area quantisation
    rows, cols = np.nonzero(sil.mask)
    # seen along +x the horizontal coordinate is y; the disc's centre column is at y = -0.2
    assert sil.u0 + (cols.mean() + 0.5) * pixel == pytest.approx(-0.2, abs=pixel)
    assert sil.mask[-1].any()  # it touches the floor, the image's bottom edge


def test_sphere_cone_gives_its_cone_angle_over_all_azimuths(sphere_cone):
    centres, radii = sphere_cone
    result = angle_of_repose_from_spheres(centres, radii, azimuths=8)
    assert len(result.flank_angles) == 16 and len(result.azimuths) == 8
    tol = sphere_tolerance_deg(31.41, CONE_HEIGHT, float(radii.mean()))
    assert result.mean_deg == pytest.approx(31.41, abs=tol)
    assert result.std_deg < 2.0 * tol
    assert result.pixel == 0.002 and result.low_fraction == DEFAULT_LOW_FRACTION


def test_stray_roots_beside_a_sphere_pile_do_not_change_its_angle(sphere_cone):
    centres, radii = sphere_cone
    clean = angle_of_repose_from_spheres(centres, radii)
    rng = np.random.default_rng(11)
    base = CONE_HEIGHT / np.tan(np.radians(31.41))
    roots = []
    for _ in range(5):  # five roots of three 40 mm spheres, lying 0.06-0.46 m clear of the toe
        phi, d = rng.uniform(0.0, 2.0 * np.pi), base + rng.uniform(0.1, 0.5)
        along = np.array([-np.sin(phi), np.cos(phi), 0.0])
        roots += [np.array([d * np.cos(phi), d * np.sin(phi), 0.04]) + k * 0.05 * along for k in (-1, 0, 1)]
    all_centres = np.vstack([centres, roots])
    all_radii = np.concatenate([radii, np.full(len(roots), 0.04)])
    strayed = angle_of_repose_from_spheres(all_centres, all_radii)
    tol = sphere_tolerance_deg(31.41, CONE_HEIGHT, float(radii.mean()))
    assert abs(strayed.mean_deg - clean.mean_deg) < tol
    assert np.max(np.abs(strayed.flank_angles_deg - clean.flank_angles_deg)) < tol
    naive = [naive_window_angles(s.mask, s.floor_line) for s in strayed.silhouettes]
    assert abs(np.mean(naive) - clean.mean_deg) > tol  # the same roots do fool the naive window


def test_sphere_views_plot_shows_every_view(tmp_path):
    pytest.importorskip("matplotlib")
    from beetdem.measure.plot import plot_sphere_views

    centres, radii = cone_of_spheres(np.radians(31.41), CONE_HEIGHT, 0.02, 0.056, candidates=10000)
    result = angle_of_repose_from_spheres(centres, radii, azimuths=4)
    out = plot_sphere_views(result, tmp_path / "views.png")
    with Image.open(out) as img:
        assert img.size[0] > 300 and img.size[1] > 200


# --- bad input ----------------------------------------------------------------------------------

@pytest.mark.parametrize("image, message", [
    (np.zeros((0, 10), dtype=bool), "empty"),
    (np.zeros((50, 80), dtype=bool), "no pile"),
    (np.ones((50, 80), dtype=bool), "whole image is pile"),
    (np.zeros(10, dtype=bool), "2-D"),
    (np.full((60, 90), 0.5), "no contrast"),
    (np.zeros((0, 0, 3), dtype=np.uint8), "empty"),
])
def test_bad_image_gives_a_clear_error(image, message):
    with pytest.raises(ValueError, match=message):
        angle_of_repose_from_image(image)


def test_pile_running_out_of_the_frame_gives_a_clear_error():
    mask = pile_mask((340, 600), np.radians(30.0), height=HEIGHT_PX, toe_left=-200.0)
    with pytest.raises(ValueError, match="toe must be inside the frame"):
        angle_of_repose_from_image(mask)


def test_bad_spheres_give_a_clear_error():
    with pytest.raises(ValueError, match="shape"):
        angle_of_repose_from_spheres(np.zeros((4, 2)), np.ones(4))
    with pytest.raises(ValueError, match="radii must be positive"):
        angle_of_repose_from_spheres(np.zeros((2, 3)), np.array([0.1, -0.1]))
    with pytest.raises(ValueError, match="no spheres"):
        angle_of_repose_from_spheres(np.zeros((0, 3)), np.zeros(0))


# --- the command line ---------------------------------------------------------------------------

@pytest.fixture()
def pile_png(tmp_path):
    path = tmp_path / "pile.png"
    img = photo(31.41, "dark-pile-grey-floor", "right-to-left x4 and top-to-bottom", right_deg=36.0)
    Image.fromarray(img).save(path)
    return path


def test_jpeg_colour_photo_gives_its_angles(tmp_path):
    grey = photo(31.41, "light-pile-grey-floor", "left-to-right x4", right_deg=36.0)
    path = tmp_path / "pile.jpg"
    tint = np.array([1.0, 0.9, 0.7])  # a warm colour cast; BT.601 luma of it is used
    Image.fromarray(np.clip(grey[..., None] * tint, 0, 255).astype(np.uint8)).save(path, quality=85)
    result = angle_of_repose_from_image(path)
    assert result.left_deg == pytest.approx(31.41, abs=image_tolerance_deg(31.41, HEIGHT_PX, 2.0))
    assert result.right_deg == pytest.approx(36.0, abs=image_tolerance_deg(36.0, HEIGHT_PX, 2.0))


def test_cli_prints_both_flanks(pile_png, capsys):
    assert cli.main(["repose-angle", str(pile_png)]) == 0
    out = capsys.readouterr().out
    assert "left flank" in out and "right flank" in out


def test_cli_json_gives_both_angles(pile_png, capsys):
    assert cli.main(["repose-angle", str(pile_png), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["left_deg"] == pytest.approx(31.41, abs=image_tolerance_deg(31.41, HEIGHT_PX, 2.0))
    assert data["right_deg"] == pytest.approx(36.0, abs=image_tolerance_deg(36.0, HEIGHT_PX, 2.0))
    assert data["polarity"] == "dark"


def test_cli_plot_saves_the_figure(pile_png, tmp_path, capsys):
    pytest.importorskip("matplotlib")
    out = tmp_path / "fit.png"
    assert cli.main(["repose-angle", str(pile_png), "--plot", str(out)]) == 0
    with Image.open(out) as img:
        assert img.size[0] > 100 and img.size[1] > 50


def test_cli_reports_a_photo_without_a_pile_as_a_user_error(tmp_path, capsys):
    path = tmp_path / "blank.png"
    Image.fromarray(np.full((80, 120), 128, dtype=np.uint8)).save(path)
    assert cli.main(["repose-angle", str(path)]) == 2
    assert "no contrast" in capsys.readouterr().err
    assert cli.main(["repose-angle", str(tmp_path / "missing.png")]) == 2


def test_a_sphere_thrown_far_from_the_pile_is_refused_naming_it_not_rendered():
    """A body ejected by a simulation (a 2500-beet unloading run left one ~700 km away) would
    need a silhouette of terapixels; the renderer refuses it and names the sphere."""
    from beetdem.measure.silhouette import render_silhouette
    centres = np.array([[0.0, 0.0, 0.05], [0.1, 0.0, 0.05], [7.1e5, 2.0e3, 5.8e5]])
    with pytest.raises(ValueError, match=r"sphere 2 at \(710000\.0, 2000\.0, 580000\.0\) m"):
        render_silhouette(centres, np.full(3, 0.04), azimuth=0.0)
