"""What the matplotlib figures share: colours, line styles, the figure size and resolution, and the
corners and sectors drawn under every trace over distance."""

from __future__ import annotations

from collections.abc import Sequence

from matplotlib.figure import Figure

from aerokit import analysis as an
from aerokit.core.results.record import Result

FORMATS = ("png", "svg", "pdf")
BASE_STYLE = {"color": "0.45", "lw": 1.0, "ls": "--"}
RESULT_COLOUR = "C0"
DPI = 110
#: text in SVG files stays text (selectable, searchable, editable), not glyph outlines
SAVE_STYLE = {"svg.fonttype": "none"}


def corners_of(result: Result, corners):
    """The corners given, or those detected on ``result`` when none are."""
    return an.detect_corners(result) if corners is None else list(corners)


def new_figure(w: float, h: float) -> Figure:
    """A figure of ``w`` by ``h`` inches, laid out by matplotlib's constrained layout (no pyplot)."""
    return Figure(figsize=(w, h), dpi=DPI, layout="constrained")


def mark_corners(ax, corners, lap: float, sectors: Sequence[float], numbers: bool = True) -> None:
    """Shade the corners, number them along the top, and draw the sector boundaries."""
    for c in corners:
        for a, b in ((c.start, min(c.end, lap)), (0.0, c.end - lap)) if c.end > lap else ((c.start, c.end),):
            if b > a:
                ax.axvspan(a, b, color="0.92", zorder=0, lw=0)
        if numbers:
            ax.text(c.apex, 1.0, str(c.number), transform=ax.get_xaxis_transform(), ha="center", va="bottom",
                    fontsize=7, color="0.3")
    for b in sectors:
        ax.axvline(b, color="0.5", lw=0.8, ls=":")


def distance_axes(fig: Figure, n: int):
    """``n`` axes in a column sharing the distance axis, labelled under the last."""
    axes = fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0]
    axes[-1].set_xlabel("distance along the centre line s (m)")
    return axes

