"""Segmenting a side-view photograph of a pile into a binary pile image.

The paper (section 3.4.1) converts the colour photograph to greyscale,
thresholds it and extracts the pile's boundary.  beetdem does the same, made
explicit and automatic:

1. **Greyscale** in [0, 1] (ITU-R BT.601 luma), EXIF orientation applied;
   a 3x3 median filter removes pixel noise.
2. **Polarity**: the top rows of the frame are assumed to show background
   (the camera is level with the pile's mid-height, the apex below the top
   edge).  The image is first divided by the top rows' brightness (smoothed
   along x), thresholded, and the pile is the class whose mean lies farther
   from the top rows'.
3. **Uneven lighting**: the background is estimated from background pixels
   only, by normalised Gaussian smoothing on a coarse grid
   (B = G*(I m) / G*(m), m the background mask, sigma = 15 % of the image),
   and the image is divided by it (flat-field correction for a lighting that
   multiplies the scene's reflectance).  Threshold, re-estimate and repeat.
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
_BACKGROUND_SIGMA = 0.15  # Gaussian sigma of the background estimate, fraction of the image size
_COARSE = 256  # the background is estimated on a grid of at most this many pixels a side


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

    Normalised convolution on a coarse grid, B = G*(I m) / G*(m), upsampled
    bilinearly to the image size; ``m`` the background mask.
    """
    if not background.any():
        raise ValueError("no background pixels to estimate the lighting from")
    step = max(1, int(np.ceil(max(grey.shape) / _COARSE)))
    g = grey[step // 2::step, step // 2::step]
    m = background[step // 2::step, step // 2::step].astype(float)
    if m.sum() == 0:
        m = ndimage.maximum_filter(background, size=step)[step // 2::step, step // 2::step].astype(float)
    sigma = _BACKGROUND_SIGMA * max(g.shape)
    num = ndimage.gaussian_filter(g * m, sigma, mode="nearest")
    den = ndimage.gaussian_filter(m, sigma, mode="nearest")
    fallback = float(np.median(grey[background]))
    small = np.where(den > 1e-3, num / np.maximum(den, 1e-12), fallback)
    zoom = (grey.shape[0] / small.shape[0], grey.shape[1] / small.shape[1])
    big = ndimage.zoom(small, zoom, order=1, mode="nearest", grid_mode=True)
    return big[: grey.shape[0], : grey.shape[1]]


def _pile_class(corrected: np.ndarray, threshold: float, polarity: str) -> np.ndarray:
    return corrected < threshold if polarity == "dark" else corrected >= threshold


def _top_band_lighting(grey: np.ndarray) -> np.ndarray:
    """First lighting estimate: the top rows' brightness, smoothed along x, carried down every column."""
    band = grey[: max(1, int(round(_TOP_BAND * grey.shape[0])))]
    profile = ndimage.gaussian_filter1d(np.median(band, axis=0), _BACKGROUND_SIGMA * grey.shape[1],
                                        mode="nearest")
    return np.broadcast_to(profile, grey.shape)


def _decide_polarity(grey: np.ndarray, threshold: float) -> str:
    """``"dark"`` if the top rows (background) lie nearer the light class's mean, else ``"light"``."""
    band = grey[: max(1, int(round(_TOP_BAND * grey.shape[0])))]
    top = float(np.median(band))
    dark_mean = float(grey[grey < threshold].mean())
    light_mean = float(grey[grey >= threshold].mean())
    to_dark, to_light = abs(top - dark_mean), abs(top - light_mean)
    if abs(to_dark - to_light) < 0.1 * (light_mean - dark_mean):
        raise ValueError(
            f"cannot tell the pile from the background: the top {band.shape[0]} rows, assumed to "
            f"be background, have median grey {top:.2f}, midway between the dark ({dark_mean:.2f}) "
            f"and light ({light_mean:.2f}) classes; pass polarity='dark' or 'light'"
        )
    return "dark" if to_light < to_dark else "light"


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
    polarity : ``"auto"`` (decided from the top rows), ``"dark"`` or ``"light"``.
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
    threshold = otsu_threshold(corrected)
    if polarity == "auto":
        polarity = _decide_polarity(corrected, threshold)
    pile = _pile_class(corrected, threshold, polarity)
    for _ in range(int(iterations)):
        background = estimate_background(grey, ~pile)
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
