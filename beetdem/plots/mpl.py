"""Lazy access to matplotlib (the ``plot`` extra): one place, one clear message."""

from __future__ import annotations

INSTALL_HINT = "pip install 'beetdem[plot]' (or pip install matplotlib)"


class PlotUnavailable(ImportError):
    """matplotlib is not installed; the message says how to install it."""


def matplotlib_missing() -> str | None:
    """``None`` when matplotlib can be imported, else a one-line reason."""
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        return f"figures need matplotlib, which is not installed: {INSTALL_HINT}"
    return None


def new_figure(width: float, height: float, dpi: int = 110):
    """A matplotlib ``Figure`` with an Agg canvas (no pyplot, no global state).

    Raises
    ------
    PlotUnavailable
        If matplotlib is not installed.
    """
    reason = matplotlib_missing()
    if reason:
        raise PlotUnavailable(reason)
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=dpi)
    FigureCanvasAgg(fig)
    return fig
