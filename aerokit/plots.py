"""Figures of a result, after Figures 7-12 of the study (matplotlib, imported only when used).

Every function takes :class:`aerokit.core.results.record.Result` objects (as from
:func:`aerokit.read_result`) and returns a :class:`matplotlib.figure.Figure`. Figures are built
without ``pyplot``, so they work under any backend (Agg included), keep no global state and
are freed with the object; in a notebook a returned figure displays itself.

.. code-block:: python

    import aerokit, aerokit.plots as ap
    c1, c4 = aerokit.read_result("c1.h5"), aerokit.read_result("c4.h5")
    ap.speed_traces(c4, baseline=c1).savefig("speed.png")
    ap.save_figures(c4, "figs/", baseline=c1, fmt="svg")   # all of them
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib import rc_context
from matplotlib.collections import LineCollection
from matplotlib.colors import Normalize
from matplotlib.figure import Figure

from aerokit import analysis as an
from aerokit.analysis.aeromap import aero_map, combined_map, element_curves, element_title
from aerokit.analysis.traces import (
    device_controls,
    label,
    racing_line,
    readable,
    static_angles,
    static_counterpart,
    subject,
    unless_unreadable,
    wheel_torque,
)
from aerokit.core.contract.aero import COMPONENTS
from aerokit.core.contract.errors import ResultFileError
from aerokit.core.results.atomic import atomic_file
from aerokit.core.results.record import Result
from aerokit.core.results.sign import delta_label, difference

FORMATS = ("png", "svg", "pdf")
BASE_STYLE = {"color": "0.45", "lw": 1.0, "ls": "--"}
RESULT_COLOUR = "C0"
DPI = 110
#: text in SVG files stays text (selectable, searchable, editable), not glyph outlines
SAVE_STYLE = {"svg.fonttype": "none"}


def _corners(result: Result, corners):
    return an.detect_corners(result) if corners is None else list(corners)


def _figure(w: float, h: float) -> Figure:
    return Figure(figsize=(w, h), dpi=DPI, layout="constrained")


def _mark_corners(ax, corners, lap: float, sectors: Sequence[float], numbers: bool = True) -> None:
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


def _distance_axes(fig: Figure, n: int):
    axes = fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0]
    axes[-1].set_xlabel("distance along the centre line s (m)")
    return axes


def track_map(result: Result, baseline: Result | None = None, *, corners=None, cmap: str = "turbo") -> Figure:
    """Fig. 9: the racing line on the track map coloured by speed, corners numbered (start and end
    marked), sector boundaries and the start line drawn; the baseline's racing line dashed."""
    tr = result.track
    fig = _figure(8.0, 7.0)
    ax = fig.subplots()
    nx, ny = -np.sin(tr.heading), np.cos(tr.heading)
    for sign, w in ((1.0, tr.width_left), (-1.0, tr.width_right)):
        ax.plot(np.append(tr.x + sign * w * nx, tr.x[0] + sign * w[0] * nx[0]),
                np.append(tr.y + sign * w * ny, tr.y[0] + sign * w[0] * ny[0]), color="0.55", lw=0.7)
    x, y = racing_line(result)
    v = an.speed(result) * 3.6
    pts = np.column_stack([np.append(x, x[0]), np.append(y, y[0])])
    lc = LineCollection(np.stack([pts[:-1], pts[1:]], axis=1), cmap=cmap, norm=Normalize(v.min(), v.max()), lw=2.2)
    lc.set_array(v)
    lc.set_label(f"{label(result)} (colour: speed)")
    ax.add_collection(lc)
    fig.colorbar(lc, ax=ax, label=f"speed of {label(result)} (km/h)", shrink=0.8)
    if baseline is not None:
        bx, by = racing_line(baseline)
        ax.plot(np.append(bx, bx[0]), np.append(by, by[0]), zorder=2.5, label=f"{label(baseline)} (baseline)",
                **{**BASE_STYLE, "color": "k", "lw": 0.8})
        ax.legend(loc="best", fontsize=8)
    span = max(np.ptp(tr.x), np.ptp(tr.y))
    L = tr.length

    def at(s):
        i = np.interp(s % L, tr.s, np.arange(tr.s.size))
        j = int(round(i)) % tr.s.size
        return tr.x[j], tr.y[j], nx[j], ny[j], max(tr.width_left[j], tr.width_right[j])

    for c in _corners(result, corners):
        px, py, qx, qy, _w = at(c.apex)
        off = (-1.0 if c.direction == "left" else 1.0) * 0.035 * span  # outside of the bend
        ax.annotate(str(c.number), (px, py), (px + off * qx, py + off * qy), ha="center", va="center",
                    fontsize=9, fontweight="bold", arrowprops={"arrowstyle": "-", "color": "0.6", "lw": 0.6})
        for s_mark in (c.start, c.end):
            mx, my, *_ = at(s_mark)
            ax.plot(mx, my, marker="o", ms=2.5, color="k", zorder=3)
    for i, b in enumerate((0.0, *tr.sectors)):
        px, py, qx, qy, w = at(b)
        ax.plot([px - 2.5 * w * qx, px + 2.5 * w * qx], [py - 2.5 * w * qy, py + 2.5 * w * qy], color="k", lw=2.0)
        ax.annotate("start / S1" if i == 0 else f"S{i + 1}", (px, py), (px + 0.03 * span * qx, py + 0.03 * span * qy),
                    fontsize=8, color="k", ha="center", va="center",
                    bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.8})
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    lap = f"lap {result.laptime:.3f} s" + (
        f" ({difference(result.laptime, baseline.laptime):+.3f} s)" if baseline is not None else "")
    ax.set_title(f"racing line: {subject(result, baseline)}, {lap}")
    return fig


def road_axes(ax, track) -> None:
    """Elevation (m, left axis) and banking and slope (deg, right axis) of a 3-D track over distance."""
    ax.plot(track.s, track.elevation - np.min(track.elevation), color="#6b4f2a", lw=1.2, label="elevation")
    ax.set_ylabel("elevation (m)")
    right = ax.twinx()
    right.plot(track.s, np.degrees(track.banking), color="#1b7837", lw=1.0, label="banking (right edge lower +)")
    right.plot(track.s, np.degrees(track.slope), color="#762a83", lw=0.8, ls="--", label="slope (uphill +)")
    right.axhline(0.0, color="k", lw=0.4)
    right.set_ylabel("banking, slope (deg)")
    lines = ax.get_lines() + right.get_lines()[:2]
    ax.legend(lines, [ln.get_label() for ln in lines], loc="upper right", fontsize=7, ncol=3)


def speed_traces(result: Result, baseline: Result | None = None, *, corners=None) -> Figure:
    """Fig. 10: speed, Δspeed and Δtime to the baseline, steering angle and total wheel torque over
    distance; on a 3-D track the elevation, banking and slope under the speed."""
    has_base = baseline is not None
    road = next((r.track for r in (result, baseline) if r is not None and r.track.three_dimensional), None)
    extra = 1 if road is not None else 0
    fig = _figure(11.0, (10.0 if has_base else 7.5) + 1.8 * extra)
    axes = _distance_axes(fig, (5 if has_base else 3) + extra)
    if road is not None:
        road_axes(axes[1], road)
        axes = np.concatenate([axes[:1], axes[2:], axes[1:2]])  # the road stays second; indices below skip it
    ref = baseline if has_base else result
    cs = _corners(ref, corners)
    lap = ref.track.length
    runs = [(result, {"color": RESULT_COLOUR, "lw": 1.2}, label(result))]
    if has_base:
        runs.append((baseline, BASE_STYLE, f"{label(baseline)} (baseline)"))
    i = 0
    for r, style, name in runs:
        axes[0].plot(r.s, an.speed(r) * 3.6, label=name, **style)
    axes[0].set_ylabel("speed (km/h)")
    axes[0].legend(loc="lower right", fontsize=8)
    if has_base:
        d = an.delta(result, baseline)
        axes[1].plot(d.s, d.dspeed * 3.6, color=RESULT_COLOUR, lw=1.0)
        axes[1].axhline(0.0, color="k", lw=0.6)
        axes[1].set_ylabel(_two_lines(delta_label("speed", label(result), label(baseline), "km/h")))
        axes[2].plot(d.s, d.dtime, color=RESULT_COLOUR, lw=1.2)
        axes[2].axhline(0.0, color="k", lw=0.6)
        axes[2].set_ylabel(_two_lines(delta_label("time", label(result), label(baseline), "s"))
                           + f"\n(< 0: {label(result)} ahead)")
        i = 2
    for r, style, name in runs:
        axes[i + 1].plot(r.s, np.degrees(r["delta"]), **style)
        axes[i + 2].plot(r.s, wheel_torque(r) / 1000.0, **style)
    axes[i + 1].set_ylabel("steering δ (deg)")
    axes[i + 2].set_ylabel("wheel torque (kN m)")
    for k, ax in enumerate(axes):
        _mark_corners(ax, cs, lap, ref.track.sectors, numbers=(k == 0))
        ax.grid(alpha=0.3)
    axes[-1].set_xlim(0.0, lap)
    fig.suptitle(f"speed and driver inputs: {subject(result, baseline)}"
                 + (" (3-D road: elevation, banking and slope under the speed)" if road is not None else ""))
    return fig


def _two_lines(text: str) -> str:
    """An axis label ``Δx (unit): a − b`` on two lines (it is written beside a short axis)."""
    return text.replace(": ", "\n", 1)


def gg_diagram(result: Result, baseline: Result | None = None, *, unit: str = "g", bins: int = 72) -> Figure:
    """Fig. 11: GG diagram (lateral against longitudinal acceleration) with the envelope of the
    result and of the baseline; the legend gives the envelope areas."""
    fig = _figure(7.0, 6.5)
    ax = fig.subplots()
    runs = [(result, RESULT_COLOUR, "-")] + ([(baseline, "0.35", "--")] if baseline is not None else [])
    areas = {}
    for r, colour, ls in reversed(runs):
        pts = an.gg_points(r, unit)
        env = an.envelope(pts, bins)
        areas[id(r)] = env.area
        ax.scatter(pts.ay, pts.ax, s=4, color=colour, alpha=0.35, lw=0)
        ey, ex = env.closed()
        name = label(r) + (" (baseline)" if r is baseline else "")
        have, n = env.coverage
        cover = "" if have == n else f", {have} of {n} sectors with data"
        ax.plot(ey, ex, color=colour, ls=ls, lw=1.6, label=f"{name}: area {env.area:.3f} {unit}²{cover}")
        if have < n:  # sectors without data: the gap is shown as such, thin and dotted, not as envelope
            gy, gx = env.gaps()
            ax.plot(gy, gx, color=colour, ls=":", lw=0.8,
                    label="no data in these directions (not in the area)" if r is result else None)
    if baseline is not None:
        ch = 100.0 * (areas[id(result)] - areas[id(baseline)]) / areas[id(baseline)]
        ax.set_title(f"GG diagram: {subject(result, baseline)}\nenvelope area {ch:+.2f} % ("
                     f"{label(result)} − {label(baseline)})")
    else:
        ax.set_title(f"GG diagram: {subject(result)}")
    ax.axhline(0.0, color="k", lw=0.5)
    ax.axvline(0.0, color="k", lw=0.5)
    ax.set_xlabel(f"lateral acceleration a_y ({unit}, left +)")
    ax.set_ylabel(f"longitudinal acceleration a_x ({unit}, forward +)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.1), fontsize=8)  # below the axes, off the points
    return fig


def aero_controls(result: Result, baseline: Result | None = None, *, corners=None) -> Figure:
    """Fig. 12: each aero control over distance (static devices as constant lines, the baseline's
    dashed), then the longitudinal (Γx, to the rear) and lateral (Γy, to the right) load transfer.
    Without active controls in either run, one panel shows the static wing angles of both on the
    scale of their bounds."""
    runs = [(result, {"color": RESULT_COLOUR, "lw": 1.1}, label(result))]
    if baseline is not None:
        runs.append((baseline, BASE_STYLE, f"{label(baseline)} (baseline)"))
    names: list[str] = []
    for r, _, _ in runs:
        names += [n for n in device_controls(r) if n not in names]
    n_aero = max(len(names), 1)
    fig = _figure(11.0, 2.0 * (n_aero + 2) + 0.6)
    axes = _distance_axes(fig, n_aero + 2)
    ref = baseline if baseline is not None else result
    cs = _corners(ref, corners)
    for ax, name in zip(axes, names):
        for r, style, lbl in runs:
            if name in r.trajectory:
                ax.plot(r.s, r[name], label=lbl, **style)
            elif (p := static_counterpart(r, name)) is not None:
                ax.axhline(p.value, label=f"{lbl}: {readable(p.name)} {p.value:.2f} (static)", **style)
        unit = result.trajectory[name].unit if name in result.trajectory else "deg"
        ax.set_ylabel(f"{readable(name)} ({unit})", fontsize=8)
        ax.legend(loc="upper right", fontsize=7)
    if not names:
        _static_angles(axes[0], runs)
    for r, style, lbl in runs:
        lt = an.load_transfer(r)
        axes[-2].plot(lt.s, lt.gamma_x / 1000.0, **style)
        axes[-1].plot(lt.s, lt.gamma_y / 1000.0, **style)
    axes[-2].set_ylabel("Γx, to the rear (kN)")
    axes[-1].set_ylabel("Γy, to the right (kN)")
    for k, ax in enumerate(axes):
        _mark_corners(ax, cs, ref.track.length, ref.track.sectors, numbers=(k == 0))
        ax.grid(alpha=0.3)
    axes[-1].set_xlim(0.0, ref.track.length)
    fig.suptitle(f"aero controls and load transfer: {subject(result, baseline)}")
    return fig


def _static_angles(ax, runs) -> None:
    """The static wing angles of every run as constant lines (one colour per parameter, the
    baseline's dashed), with the y-axis over the parameters' bounds so that an angle is seen
    against the range it could take; the panel's title says there are no active controls."""
    names: list[str] = []
    for r, _, _ in runs:
        names += [p.name for p in static_angles(r) if p.name not in names]
    lows, highs = [0.0], []
    for k, pname in enumerate(names):
        for r, style, lbl in runs:
            p = next((q for q in r.parameters if q.name == pname), None)
            if p is None:
                continue
            ax.axhline(p.value, **{**style, "color": f"C{k}"}, label=f"{readable(pname)}: {p.value:.2f} deg ({lbl})")
            lows += [p.value] + ([p.lower] if np.isfinite(p.lower) else [])
            highs += [p.value] + ([p.upper] if np.isfinite(p.upper) else [])
    if highs:
        lo, hi = min(lows), max(highs)
        pad = 0.05 * (hi - lo or 1.0)
        ax.set_ylim(lo - pad, hi + pad)
    ax.set_ylabel("static wing angle (deg)", fontsize=8)
    if names:
        ax.legend(loc="center left", bbox_to_anchor=(1.0, 0.5), fontsize=7, title_fontsize=7,
                  title="no active aero controls:\nstatic angles (axis: their bounds)")


def aero_elements(result: Result) -> Figure | None:
    """Fig. 7: every element of the result's aero map, each component's increment over the
    element's range (None when the run has no aero map)."""
    amap = aero_map(result)
    if amap is None or not amap.elements:
        return None
    els = list(amap.elements.values())
    cols = min(len(els), 2)
    rows = -(-len(els) // cols)
    fig = _figure(5.0 * cols, 3.4 * rows)
    axes = np.atleast_1d(fig.subplots(rows, cols, squeeze=False)).reshape(-1)
    for ax, e in zip(axes, els):
        angle, curves = element_curves(e)
        for comp, vals in curves.items():
            ax.plot(angle, vals, label=f"Δ{comp}", color=f"C{COMPONENTS.index(comp)}")  # one colour per component
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_title(element_title(e), fontsize=10)
        ax.set_xlabel(f"angle ({e.unit})")
        ax.set_ylabel("coefficient increment (-)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    for ax in axes[len(els):]:
        ax.set_visible(False)
    fig.suptitle(f"aero map elements (Eq. 25): {Path(amap.source).name}")
    return fig


def aero_combined(result: Result, levels: int = 14) -> Figure | None:
    """Fig. 8: downforce coefficient, rear share of downforce and drag coefficient of the car over
    symmetric front and rear wing angles (None when the map has no front and rear wings)."""
    amap = aero_map(result)
    cm = combined_map(amap) if amap is not None else None
    if cm is None:
        return None
    fig = _figure(14.0, 4.4)
    axes = fig.subplots(1, 3)
    for ax, data, name in zip(axes, (cm.CDF, cm.balance, cm.CD),
                              ("downforce coefficient -C_L (-)", "rear share of downforce (-)", "drag coefficient C_D (-)")):
        cf = ax.contourf(cm.front, cm.rear, data, levels=levels, cmap="viridis")
        ax.contour(cm.front, cm.rear, data, levels=levels, colors="k", linewidths=0.3)
        fig.colorbar(cf, ax=ax, label=name)
        ax.set_xlabel(f"front wing angle ({'+'.join(cm.front_names)}, deg)")
        ax.set_ylabel(f"rear wing angle ({'+'.join(cm.rear_names)}, deg)")
        ax.set_title(name, fontsize=10)
    fig.suptitle("symmetric front and rear wing actuation (Eqs. 25-26)")
    return fig


def mesh_spacing(result: Result, *, corners=None) -> Figure | None:
    """The mesh: each interval's length over distance and its error estimate (the re-integration
    defect relative to the states' scales, log scale), for a uniform or an adaptive mesh (None for
    a result written before the estimate was stored)."""
    err = result.interval_error
    s = np.asarray(result.mesh["s"], float)
    if err is None or s.size != np.size(err) + 1:
        return None
    fig = _figure(11.0, 5.0)
    axes = _distance_axes(fig, 2)
    h = np.diff(s)
    axes[0].stairs(h, s, color=RESULT_COLOUR, lw=1.2)
    axes[0].set_ylabel("interval length h (m)")
    axes[0].set_ylim(0.0, 1.1 * float(h.max()))
    e = np.where(np.asarray(err, float) > 0, err, np.nan)
    axes[1].stairs(e, s, color="C3", lw=1.0)
    if np.any(np.isfinite(e)):
        axes[1].set_yscale("log")
    axes[1].set_ylabel("error estimate (-)")
    cs = _corners(result, corners)
    for k, ax in enumerate(axes):
        _mark_corners(ax, cs, result.track.length, result.track.sectors, numbers=(k == 0))
        ax.grid(alpha=0.3)
    axes[-1].set_xlim(0.0, result.track.length)
    g = result.grid
    what = (f"adaptive, {g.get('rounds')} rounds" if g.get("mesh") == "adaptive" else "uniform")
    fig.suptitle(f"mesh ({what}): {h.size} intervals of {h.min():.2f} to {h.max():.2f} m: {label(result)}")
    return fig


def energy_traces(result: Result, baseline: Result | None = None, *, corners=None) -> Figure | None:
    """Battery energy and power over distance, with the speed, and the stretches where the car
    coasts (shaded; darker when braking follows: lift and coast). None without battery power."""
    from aerokit.analysis.energy import battery_energy_used, coasting, has_energy

    if not has_energy(result):
        return None
    has_base = baseline is not None and has_energy(baseline)
    fig = _figure(11.0, 7.5)
    axes = _distance_axes(fig, 3)
    lap = result.track.length
    runs = [(result, {"color": RESULT_COLOUR, "lw": 1.2}, label(result))]
    if has_base:
        runs.append((baseline, BASE_STYLE, f"{label(baseline)} (baseline)"))
    for r, style, name in runs:
        axes[0].plot(r.s, an.speed(r) * 3.6, label=name, **style)
        axes[1].plot(r.s, r["battery_power"] / 1e3, **style)
        axes[2].plot(r.s, battery_energy_used(r), **style)
    axes[0].set_ylabel("speed (km/h)")
    axes[0].legend(loc="lower right", fontsize=8)
    axes[1].axhline(0.0, color="k", lw=0.6)
    axes[1].set_ylabel("battery power (kW)\n(< 0: regenerating)")
    axes[2].set_ylabel("battery energy used (kWh)")
    coast = coasting(result)
    for ax in axes:
        for c in coast:
            ax.axvspan(c.start, c.end, color="C2", alpha=0.35 if c.before_braking else 0.12, lw=0, zorder=0)
        ax.grid(alpha=0.3)
    lifted = sum(c.length for c in coast if c.before_braking)
    axes[0].set_title(f"shaded: coasting, darker where braking follows (lift and coast, {lifted:.0f} m)",
                      fontsize=9)
    axes[-1].set_xlim(0.0, lap)
    e = result.energy() or {}
    fig.suptitle(f"battery energy and power: {subject(result, baseline if has_base else None)}"
                 + (f"\nnet {e['net_kWh']:.3f} kWh, recovered {e['recovered_kWh']:.3f} kWh" if e else ""))
    return fig


#: figure name -> (function, takes a baseline)
FIGURES = {
    "track_map": (track_map, True),
    "speed": (speed_traces, True),
    "gg": (gg_diagram, True),
    "aero_controls": (aero_controls, True),
    "aero_elements": (aero_elements, False),
    "aero_combined": (aero_combined, False),
    "mesh": (mesh_spacing, False),
    "energy": (energy_traces, True),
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
    fig = _figure(6.0, 4.0)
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
