"""Figures of the lap, after Figures 9-11 of the study: the racing line on the track map, speed
and driver inputs over distance (the road of a 3-D track under them), the GG diagram, the mesh,
and what the components integrate and carry (matplotlib, no pyplot)."""

from __future__ import annotations

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.colors import Normalize
from matplotlib.figure import Figure

from aerokit import analysis as an
from aerokit.analysis.traces import label, racing_line, subject, wheel_torque
from aerokit.core.results.record import Result
from aerokit.core.results.sign import delta_label, difference

from .figure_style import BASE_STYLE, RESULT_COLOUR, corners_of, distance_axes, mark_corners, new_figure


def track_map(result: Result, baseline: Result | None = None, *, corners=None, cmap: str = "turbo") -> Figure:
    """Fig. 9: the racing line on the track map coloured by speed, corners numbered (start and end
    marked), sector boundaries and the start line drawn; the baseline's racing line dashed."""
    tr = result.track
    fig = new_figure(8.0, 7.0)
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

    for c in corners_of(result, corners):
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
    fig = new_figure(11.0, (10.0 if has_base else 7.5) + 1.8 * extra)
    axes = distance_axes(fig, (5 if has_base else 3) + extra)
    if road is not None:
        road_axes(axes[1], road)
        axes = np.concatenate([axes[:1], axes[2:], axes[1:2]])  # the road stays second; indices below skip it
    ref = baseline if has_base else result
    cs = corners_of(ref, corners)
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
        mark_corners(ax, cs, lap, ref.track.sectors, numbers=(k == 0))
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
    fig = new_figure(7.0, 6.5)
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


def mesh_spacing(result: Result, *, corners=None) -> Figure | None:
    """The mesh: each interval's length over distance and its error estimate (the re-integration
    defect relative to the states' scales, log scale), for a uniform or an adaptive mesh (None for
    a result written before the estimate was stored)."""
    err = result.interval_error
    s = np.asarray(result.mesh["s"], float)
    if err is None or s.size != np.size(err) + 1:
        return None
    fig = new_figure(11.0, 5.0)
    axes = distance_axes(fig, 2)
    h = np.diff(s)
    axes[0].stairs(h, s, color=RESULT_COLOUR, lw=1.2)
    axes[0].set_ylabel("interval length h (m)")
    axes[0].set_ylim(0.0, 1.1 * float(h.max()))
    e = np.where(np.asarray(err, float) > 0, err, np.nan)
    axes[1].stairs(e, s, color="C3", lw=1.0)
    if np.any(np.isfinite(e)):
        axes[1].set_yscale("log")
    axes[1].set_ylabel("error estimate (-)")
    cs = corners_of(result, corners)
    for k, ax in enumerate(axes):
        mark_corners(ax, cs, result.track.length, result.track.sectors, numbers=(k == 0))
        ax.grid(alpha=0.3)
    axes[-1].set_xlim(0.0, result.track.length)
    g = result.grid
    what = (f"adaptive, {g.get('rounds')} rounds" if g.get("mesh") == "adaptive" else "uniform")
    fig.suptitle(f"mesh ({what}): {h.size} intervals of {h.min():.2f} to {h.max():.2f} m: {label(result)}")
    return fig


def component_traces(result: Result, baseline: Result | None = None, *, corners=None) -> Figure | None:
    """What the components integrate and carry, over distance: the speed; every integrated output
    (one axis per unit) and its integral since the start (a powertrain's power and energy); every
    component state, with its end bounds dashed. Stretches where the car coasts are shaded, darker
    where braking follows (lift and coast). None when the result has neither."""
    from aerokit.analysis.coasting import coasting
    from aerokit.analysis.integrals import (cumulative, integrated_outputs, shown_integral, shown_output,
                                            shown_state, states)

    outputs, carried = integrated_outputs(result), states(result)
    if not outputs and not carried:
        return None
    by_unit: dict[str, list[str]] = {}
    for c in outputs:
        by_unit.setdefault(result.trajectory[c].unit, []).append(c)
    panels = [("speed", None)] + [(u, cs) for u, cs in by_unit.items()] + [(u, cs) for u, cs in by_unit.items()]
    n_out = len(by_unit)
    fig = new_figure(11.0, 2.2 + 1.9 * (len(panels) + len(carried)))
    axes = distance_axes(fig, len(panels) + len(carried))
    runs = [(result, 1.2, "-", label(result))]
    if baseline is not None:
        runs.append((baseline, BASE_STYLE.get("lw", 1.0), BASE_STYLE.get("ls", "--"), f"{label(baseline)} (baseline)"))
    for r, lw, ls, name in runs:
        axes[0].plot(r.s, an.speed(r) * 3.6, color=RESULT_COLOUR if r is result else BASE_STYLE["color"], lw=lw,
                     ls=ls, label=name)
    axes[0].set_ylabel("speed (km/h)")
    axes[0].legend(loc="lower right", fontsize=8)
    for k, (_unit, channels) in enumerate(panels[1:]):
        ax, integral = axes[1 + k], k >= n_out
        for j, c in enumerate(channels):
            sh = shown_integral(result, c) if integral else shown_output(result, c)
            for r, lw, ls, name in runs:
                if c not in r.trajectory:
                    continue
                y = cumulative(r, c) if integral else np.asarray(r[c], float)
                ax.plot(r.s, y * sh.scale, color=f"C{j}", lw=lw, ls=ls,
                        label=sh.label if r is result else None)
        ax.set_ylabel(f"{'integrated' if integral else 'output'} ({sh.unit})")
        if not integral:
            ax.axhline(0.0, color="k", lw=0.6)
        ax.legend(loc="upper left", fontsize=7, ncol=min(len(channels), 4))
    for k, rec in enumerate(carried):
        ax, sh = axes[len(panels) + k], shown_state(rec)
        for r, lw, ls, _name in runs:
            if sh.channel in r.trajectory:
                ax.plot(r.s, np.asarray(r[sh.channel], float) * sh.scale, color="C4", lw=lw, ls=ls)
        for bound in ("end_lower", "end_upper"):
            if (b := rec.get(bound)) is not None and np.isfinite(b):
                ax.axhline(b * sh.scale, color="k", lw=0.8, ls=":", label=f"{bound.replace('_', ' ')} bound")
        ax.set_ylabel(f"{sh.channel}\n({sh.unit})")
        if ax.get_legend_handles_labels()[0]:
            ax.legend(loc="upper left", fontsize=7)
    coast = coasting(result)
    for ax in axes:
        for c in coast:
            ax.axvspan(c.start, c.end, color="C2", alpha=0.35 if c.before_braking else 0.12, lw=0, zorder=0)
        ax.grid(alpha=0.3)
    lifted = sum(c.length for c in coast if c.before_braking)
    axes[0].set_title(f"shaded: coasting, darker where braking follows (lift and coast, {lifted:.0f} m)", fontsize=9)
    axes[-1].set_xlim(0.0, result.track.length)
    net = [f"{s.label} {s.value:.3f} {s.unit}" for s in result.summaries if s.take == "net"][:3]
    fig.suptitle(f"components over the lap: {subject(result, baseline)}" + (f"\n{', '.join(net)}" if net else ""))
    return fig
