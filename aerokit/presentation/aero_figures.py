"""Figures of the aerodynamics, after Figures 7, 8 and 12 of the study: the aero controls and
the load transfer over distance, the aero map's elements and the combined front and rear map
(matplotlib, no pyplot)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from aerokit import analysis as an
from aerokit.analysis.aeromap import aero_map, combined_map, element_curves, element_title
from aerokit.analysis.traces import device_controls, label, readable, static_angles, static_counterpart, subject
from aerokit.core.contract.aero import COMPONENTS
from aerokit.core.results.record import Result

from .figure_style import BASE_STYLE, RESULT_COLOUR, corners_of, distance_axes, mark_corners, new_figure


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
    fig = new_figure(11.0, 2.0 * (n_aero + 2) + 0.6)
    axes = distance_axes(fig, n_aero + 2)
    ref = baseline if baseline is not None else result
    cs = corners_of(ref, corners)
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
        mark_corners(ax, cs, ref.track.length, ref.track.sectors, numbers=(k == 0))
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
    fig = new_figure(5.0 * cols, 3.4 * rows)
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
    fig = new_figure(14.0, 4.4)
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


