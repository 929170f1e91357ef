"""Segmenting a side-view photograph of a pile into a binary pile image.

The paper (section 3.4.1) converts the colour photograph to greyscale,
thresholds it and extracts the pile's boundary.  beetdem does the same, made
explicit and automatic:

1. **Greyscale** in [0, 1] (ITU-R BT.601 luma), EXIF orientation applied;
   a 3x3 median filter removes pixel noise.
2. **Polarity**: the top rows of the frame are assumed to show background
   and the frame's centre the pile (the camera aimed at the pile, level with
   its mid-height, the apex below the top edge: section 2.2.2).  The image is
   first divided by the top rows' brightness (smoothed along x); the pile is
   dark if the centre is darker than the top rows, and the first split is
   at the geometric mean of the two levels.
3. **Uneven lighting**: the background brightness B is estimated from the
   background pixels above the pile's base only (a floor of another
   brightness would bias it), by locally linear normalised Gaussian
   smoothing on a coarse grid (sigma = 15 % of the image's height and width;
   :func:`estimate_background`), and the image is divided by it (flat-field
   correction for a lighting that multiplies the scene's reflectance).
   Threshold, re-estimate and repeat (two rounds).
4. **Threshold**: Otsu's (1979) between-class-variance maximum, on the
   corrected image.  Opening, closing and hole filling (3x3) clean the mask.
5. **Floor**: if the largest pile-class component runs into the left or the
   right edge of the frame, a floor in view segments (at least partly) with
   the pile; its upper edge at the frame's side(s) is the floor line (both
   sides, when seen, must agree: a levelled camera, toes inside the frame).
   Otherwise the floor segments as background and the base of the pile is
   the lowest row of its largest component.  Either way the heights of the
   boundary are measured from that line, so a floor strip in the pile's
   class is simply boundary at height ~0, outside the stable region.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import ndimage

_TOP_BAND = 0.05  # fraction of the height taken as the top rows (background)
_SIDE_BAND = 0.02  # fraction of the width taken as the frame's side columns
_BACKGROUND_SIGMA = 0.15  # Gaussian sigma of the background estimate, fraction of height / width
_COARSE = 128  # the background is estimated on a grid of at most this many pixels a side


@dataclass(frozen=True)
class Segmentation:
    """A photograph split into pile and background.

    Attributes
    ----------
    mask : bool array, True = pile (after clean-up).
    floor_line : row coordinate (pixel edges) of a floor seen in the frame, or
        ``None`` when the floor segments as background (the pile's base is then
        its lowest row).
    threshold : Otsu threshold on the lighting-corrected image.
    polarity : ``"dark"`` (pile darker than background) or ``"light"``.
    corrected : the lighting-corrected greyscale image the threshold applies to.
    """

    mask: np.ndarray
    floor_line: float | None
    threshold: float
    polarity: str
    corrected: np.ndarray


def load_greyscale(source) -> np.ndarray:
    """Greyscale image in [0, 1] from a PNG/JPEG path or an array.

    Arrays: 2-D (grey) or (h, w, 3|4) (RGB[A]); integer arrays are scaled by
    their dtype's maximum, float arrays are taken as already in [0, 1].
    Luma Y = 0.299 R + 0.587 G + 0.114 B (ITU-R BT.601).
    """
    if isinstance(source, (str, Path)):
        from PIL import Image, ImageOps, UnidentifiedImageError

        path = Path(source)
        if not path.is_file():
            raise FileNotFoundError(f"no such image file: {str(path)!r}")
        try:
            with Image.open(path) as img:
                img = ImageOps.exif_transpose(img)
                arr = np.asarray(img.convert("RGB"))
        except UnidentifiedImageError as exc:
            raise ValueError(f"{str(path)!r} is not an image Pillow can read") from exc
    else:
        arr = np.asarray(source)
    if arr.size == 0:
        raise ValueError(f"the image is empty (shape {arr.shape})")
    if np.issubdtype(arr.dtype, np.integer):
        arr = arr.astype(float) / float(np.iinfo(arr.dtype).max)
    elif arr.dtype == bool:
        arr = arr.astype(float)
    else:
        arr = arr.astype(float)
    if arr.ndim == 3 and arr.shape[2] in (3, 4):
        arr = arr[..., :3] @ np.array([0.299, 0.587, 0.114])
    if arr.ndim != 2:
        raise ValueError(f"an image must be 2-D grey or (h, w, 3|4) colour; got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError("the image contains non-finite values")
    return arr


def otsu_threshold(values, bins: int = 256) -> float:
    """Otsu's threshold: the cut maximising the between-class variance.

    sigma_B^2(t) = w0(t) w1(t) (mu0(t) - mu1(t))^2 over a ``bins``-bin
    histogram (Otsu 1979, IEEE Trans. SMC 9:62-66).  The threshold is the
    upper edge of the last bin of the lower class.
    """
    v = np.asarray(values, dtype=float).ravel()
    lo, hi = float(v.min()), float(v.max())
    if not hi > lo:
        raise ValueError(f"the image has no contrast (every pixel is {lo:g}); cannot threshold it")
    hist, edges = np.histogram(v, bins=bins, range=(lo, hi))
    p = hist / hist.sum()
    centres = 0.5 * (edges[:-1] + edges[1:])
    w0 = np.cumsum(p)[:-1]
    m0 = np.cumsum(p * centres)[:-1]
    mt = float(np.sum(p * centres))
    w1 = 1.0 - w0
    with np.errstate(divide="ignore", invalid="ignore"):
        sb = (mt * w0 - m0) ** 2 / (w0 * w1)
    sb[~np.isfinite(sb)] = -1.0
    return float(edges[1 + int(np.argmax(sb))])


def estimate_background(grey: np.ndarray, background: np.ndarray) -> np.ndarray:
    """Smooth large-scale background brightness from the background pixels only.

    Locally linear normalised convolution on a coarse grid: at every pixel p
    the plane B = a + b x + c y minimising
    sum_q G(p - q) m_q (I_q - a - b x_q - c y_q)^2 (G a Gaussian, m the
    background mask) is evaluated at p; the weighted moments are Gaussian
    filters of m, m x, m y, ... .  A plane reproduces a linear lighting
    gradient exactly, also next to and inside the pile where the background
    pixels lie on one side only (a locally constant estimate would be biased
    there).  Far from every background pixel the moments of a 4x wider
    Gaussian, weighted 1/100, take over smoothly.  The result is upsampled
    bilinearly to the image size.
    """
    if not background.any():
        raise ValueError("no background pixels to estimate the lighting from")
    step = max(1, int(np.ceil(max(grey.shape) / _COARSE)))
    g = grey[step // 2::step, step // 2::step]
    m = background[step // 2::step, step // 2::step].astype(float)
    if m.sum() == 0:
        m = ndimage.maximum_filter(background, size=step)[step // 2::step, step // 2::step].astype(float)
    y, x = np.meshgrid(np.linspace(-1.0, 1.0, g.shape[0]), np.linspace(-1.0, 1.0, g.shape[1]),
                       indexing="ij")
    basis = (np.ones_like(x), x, y)
    sigma = np.array([_BACKGROUND_SIGMA * g.shape[0], _BACKGROUND_SIGMA * g.shape[1]])

    def moments(field):
        return (ndimage.gaussian_filter(m * field, sigma, mode="nearest")
                + 1e-2 * ndimage.gaussian_filter(m * field, 4.0 * sigma, mode="nearest"))

    gram = np.empty(g.shape + (3, 3))
    rhs = np.empty(g.shape + (3,))
    for i in range(3):
        rhs[..., i] = moments(basis[i] * g)
        for j in range(i, 3):
            gram[..., i, j] = gram[..., j, i] = moments(basis[i] * basis[j])
    ridge = 1e-6 * gram[..., 0, 0][..., None, None] * np.eye(3)
    coef = np.linalg.solve(gram + ridge, rhs[..., None])[..., 0]
    small = coef[..., 0] + coef[..., 1] * x + coef[..., 2] * y
    small = np.clip(small, 0.25 * float(g[m > 0].min(initial=1.0)) + 1e-3, None)
    zoom = (grey.shape[0] / small.shape[0], grey.shape[1] / small.shape[1])
    big = ndimage.zoom(small, zoom, order=1, mode="nearest", grid_mode=True)
    return big[: grey.shape[0], : grey.shape[1]]


def _wall(pile: np.ndarray) -> np.ndarray:
    """Background pixels above the pile's base: a floor in the background class is left out.

    The base is the floor line where a floor segments with the pile at a side
    of the frame (:func:`find_floor_line`), else the lowest row of the largest
    pile-class component.
    """
    labels, n = ndimage.label(pile, structure=np.ones((3, 3), dtype=bool))
    if n == 0:
        return ~pile
    try:
        base = find_floor_line(pile)
    except ValueError:  # sides disagree in an intermediate segmentation
        base = None
    if base is None:
        areas = ndimage.sum_labels(pile, labels, np.arange(1, n + 1))
        base = ndimage.find_objects(labels)[int(np.argmax(areas))][0].stop
    wall = ~pile
    wall[int(np.ceil(base)):] = False
    return wall if wall.any() else ~pile


def _pile_class(corrected: np.ndarray, threshold: float, polarity: str) -> np.ndarray:
    return corrected < threshold if polarity == "dark" else corrected >= threshold


def _top_band_lighting(grey: np.ndarray) -> np.ndarray:
    """First lighting estimate: the top rows' brightness, smoothed along x, carried down every column."""
    band = grey[: max(1, int(round(_TOP_BAND * grey.shape[0])))]
    profile = ndimage.gaussian_filter1d(np.median(band, axis=0), _BACKGROUND_SIGMA * grey.shape[1],
                                        mode="nearest")
    return np.broadcast_to(profile, grey.shape)


def _centre_and_top_levels(corrected: np.ndarray) -> tuple[float, float]:
    """Median brightness of the top rows (background) and of the frame's centre (pile)."""
    rows, cols = corrected.shape
    top = corrected[: max(1, int(round(_TOP_BAND * rows)))]
    r0, r1 = int(0.45 * rows), max(int(0.45 * rows) + 1, int(0.55 * rows))
    c0, c1 = int(0.45 * cols), max(int(0.45 * cols) + 1, int(0.55 * cols))
    return float(np.median(top)), float(np.median(corrected[r0:r1, c0:c1]))


def _clean(pile: np.ndarray) -> np.ndarray:
    """3x3 opening then closing (edge-replicated, so the frame's border is not eroded), holes filled."""
    square = np.ones((3, 3), dtype=bool)
    padded = np.pad(pile, 2, mode="edge")
    padded = ndimage.binary_closing(ndimage.binary_opening(padded, structure=square), structure=square)
    return ndimage.binary_fill_holes(padded[2:-2, 2:-2])


def find_floor_line(mask: np.ndarray) -> float | None:
    """Floor line (row coordinate) of a floor that segments with the pile, else ``None``.

    The floor is (at least partly) in the pile's class when the largest
    component fills the frame's left or right side strip in every column of
    the strip; the median top row of the component there is the floor line.
    When both sides show it they must agree within 5 % of the image height
    (a levelled camera, and toes inside the frame).
    """
    labels, n = ndimage.label(mask, structure=np.ones((3, 3), dtype=bool))
    if n == 0:
        raise ValueError("no pile in the image after thresholding")
    areas = ndimage.sum_labels(mask, labels, np.arange(1, n + 1))
    main = labels == 1 + int(np.argmax(areas))
    w = max(1, int(round(_SIDE_BAND * mask.shape[1])))
    tops = [float(np.median(np.argmax(strip, axis=0)))
            for strip in (main[:, :w], main[:, -w:]) if strip.any(axis=0).all()]
    if not tops:
        return None
    if len(tops) == 2 and abs(tops[0] - tops[1]) > 0.05 * mask.shape[0]:
        raise ValueError(
            f"the pile runs into the frame's sides at different heights (rows {tops[0]:.0f} and "
            f"{tops[1]:.0f}): is the pile wider than the image, or the camera not level?"
        )
    return float(np.mean(tops))


def segment_pile(source, polarity: str = "auto", iterations: int = 2) -> Segmentation:
    """Greyscale, lighting correction, Otsu threshold, clean-up and floor line of a photograph.

    Parameters
    ----------
    source : path to a PNG/JPEG, or an image array (see :func:`load_greyscale`).
    polarity : ``"auto"`` (decided from the top rows and the centre), ``"dark"`` or ``"light"``.
    iterations : rounds of background estimation and re-thresholding.
    """
    if polarity not in ("auto", "dark", "light"):
        raise ValueError(f"polarity must be 'auto', 'dark' or 'light'; got {polarity!r}")
    grey = load_greyscale(source)
    if min(grey.shape) < 8:
        raise ValueError(f"the image is too small to measure ({grey.shape[0]} x {grey.shape[1]} pixels)")
    grey = ndimage.median_filter(grey, size=3, mode="nearest")
    otsu_threshold(grey)  # fails clearly on an image without contrast
    corrected = grey / np.maximum(_top_band_lighting(grey), 1.0 / 255.0)
    top, centre = _centre_and_top_levels(corrected)
    if polarity == "auto":
        if abs(np.log(max(centre, 1e-6) / max(top, 1e-6))) < np.log(1.2):
            raise ValueError(
                f"cannot tell the pile from the background: the frame's centre (assumed pile) and "
                f"its top rows (assumed background) are equally bright ({centre:.2f} vs {top:.2f} "
                f"after lighting correction); pass polarity='dark' or 'light'"
            )
        polarity = "dark" if centre < top else "light"
    centre_is_pile = centre * 1.2 < top if polarity == "dark" else centre > 1.2 * top
    if centre_is_pile:
        threshold = float(np.sqrt(max(top, 1e-6) * max(centre, 1e-6)))
    else:  # a polarity given by the caller, with the pile off-centre
        threshold = otsu_threshold(corrected)
    pile = _pile_class(corrected, threshold, polarity)
    for _ in range(int(iterations)):
        background = estimate_background(grey, _wall(pile))
        corrected = grey / np.maximum(background, 1.0 / 255.0)
        threshold = otsu_threshold(corrected)
        pile = _pile_class(corrected, threshold, polarity)
    pile = _clean(pile)
    if not pile.any():
        raise ValueError("no pile found in the image after thresholding")
    if pile.all():
        raise ValueError("the whole image segments as pile: no background to find a boundary against")
    return Segmentation(mask=pile, floor_line=find_floor_line(pile), threshold=threshold,
                        polarity=polarity, corrected=corrected)
