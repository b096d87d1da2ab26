"""Figures of a result, after Figures 7-12 of the study (matplotlib, imported only when used).

Every function takes :class:`aerokit.core.results.record.Result` objects (as from
:func:`aerokit.read_result`) and returns a :class:`matplotlib.figure.Figure`. Figures are built
without ``pyplot``, so they work under any backend (Agg included), keep no global state and
are freed with the object; in a notebook a returned figure displays itself.

.. code-block:: python

    import aerokit
    from aerokit.presentation import plots as ap
    c1, c4 = aerokit.read_result("c1.h5"), aerokit.read_result("c4.h5")
    ap.speed_traces(c4, baseline=c1).savefig("speed.png")
    ap.save_figures(c4, "figs/", baseline=c1, fmt="svg")   # all of them
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from matplotlib import rc_context
from matplotlib.figure import Figure

from aerokit import analysis as an
from aerokit.analysis.traces import unless_unreadable
from aerokit.core.contract.errors import ResultFileError
from aerokit.core.results.atomic import atomic_file
from aerokit.core.results.record import Result

from .aero_figures import aero_combined, aero_controls, aero_elements
from .figure_style import FORMATS, SAVE_STYLE, new_figure
from .lap_figures import component_traces, gg_diagram, mesh_spacing, road_axes, speed_traces, track_map

__all__ = ["FIGURES", "FORMATS", "aero_combined", "aero_controls", "aero_elements", "all_figures", "component_traces",
           "gg_diagram", "mesh_spacing", "road_axes", "save_figure", "save_figures", "save_sweep_figures",
           "speed_traces", "sweep_laptime", "track_map"]

#: figure name -> (function, takes a baseline)
FIGURES = {
    "track_map": (track_map, True),
    "speed": (speed_traces, True),
    "gg": (gg_diagram, True),
    "aero_controls": (aero_controls, True),
    "aero_elements": (aero_elements, False),
    "aero_combined": (aero_combined, False),
    "mesh": (mesh_spacing, False),
    "components": (component_traces, True),
}


def all_figures(result: Result, baseline: Result | None = None, skipped: list[str] | None = None
                ) -> dict[str, Figure]:
    """Every figure of a result (against ``baseline`` where that applies), by name. Figures that
    do not apply (no aero map) are left out; so are the aero-map figures when the map file
    cannot be read here, with the reason appended to ``skipped``."""
    cs = an.detect_corners(baseline if baseline is not None else result)
    out = {}
    for name, (fn, takes_base) in FIGURES.items():
        kwargs = {"corners": cs} if name in ("track_map", "speed", "aero_controls", "mesh") else {}
        args = (result, baseline) if takes_base else (result,)
        fig = unless_unreadable(name, lambda: fn(*args, **kwargs), skipped)  # noqa: B023 (called at once)
        if fig is not None:
            out[name] = fig
    return out


def save_figure(fig: Figure, path: str | Path, fmt: str | None = None) -> Path:
    """Write ``fig`` atomically (:func:`aerokit.core.results.atomic.atomic_file`)."""
    path = Path(path)
    fmt = fmt or path.suffix.lstrip(".") or "png"
    if fmt not in FORMATS:
        raise ValueError(f"format must be one of {', '.join(FORMATS)} (got {fmt!r})")
    with atomic_file(path, overwrite=True) as fh, rc_context(SAVE_STYLE):
        fig.savefig(fh, format=fmt)
    return path


def save_figures(result: Result, out_dir: str | Path, baseline: Result | None = None, fmt: str = "png",
                 overwrite: bool = True, skipped: list[str] | None = None) -> list[Path]:
    """Write :func:`all_figures` to ``out_dir`` as ``<name>.<fmt>``; returns the paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, fig in all_figures(result, baseline, skipped).items():
        path = out / f"{name}.{fmt}"
        if path.exists() and not overwrite:
            raise FileExistsError(f"{path} already exists; pass --overwrite")
        paths.append(save_figure(fig, path, fmt))
    return paths


def sweep_laptime(rows: Sequence[dict], key: str) -> Figure:
    """Lap time against one swept value; one line per combination of the other swept values."""
    from aerokit.core.results.sweep_index import index_keys

    others = [k for k in index_keys(rows) if k != key]
    series: dict[tuple, list[tuple[float, float]]] = {}
    for r in rows:
        lap = r.get("laptime_s")
        if r.get("status") != "ok" or not isinstance(lap, (int, float)) or not isinstance(r.get(key), (int, float)):
            continue
        tag = (r.get("config"), r.get("track"), *[r.get(k) for k in others])
        series.setdefault(tag, []).append((float(r[key]), float(lap)))
    fig = new_figure(6.0, 4.0)
    ax = fig.add_subplot()
    multi_cfg = len({r.get("config") for r in rows}) > 1
    multi_trk = len({r.get("track") for r in rows}) > 1
    for tag, pts in series.items():
        pts.sort()
        bits = ([Path(str(tag[0])).stem] if multi_cfg else []) + ([str(tag[1])] if multi_trk else [])
        bits += [f"{k} = {v:g}" if isinstance(v, float) else f"{k} = {v}" for k, v in zip(others, tag[2:])]
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", label=", ".join(bits) or None)
    ax.set_xlabel(key)
    ax.set_ylabel("lap time (s)")
    ax.grid(alpha=0.3)
    if any(len(t) > 2 or others for t in series) and len(series) > 1:
        ax.legend(fontsize=7)
    ax.set_title(f"lap time against {key}")
    return fig


def save_sweep_figures(rows: Sequence[dict], out_dir: str | Path, fmt: str = "png",
                       overwrite: bool = False) -> list[Path]:
    """One figure per numeric swept value of a sweep index: ``sweep_<key>.<fmt>``."""
    from aerokit.core.results.sweep_index import index_keys

    keys = [k for k in index_keys(rows) if any(isinstance(r.get(k), (int, float)) for r in rows)]
    if not keys:
        raise ResultFileError("this sweep index has no numeric swept values to draw")
    out = Path(out_dir)
    paths = []
    for key in keys:
        path = out / f"sweep_{key.replace('.', '_')}.{fmt}"
        if path.exists() and not overwrite:
            raise ResultFileError(f"{path} already exists; choose another --out or pass --overwrite")
        paths.append(save_figure(sweep_laptime(rows, key), path, fmt))
    return paths
