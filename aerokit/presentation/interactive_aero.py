"""The interactive figures of the aero map (Bokeh), after Figures 7 and 8 of the study."""

from __future__ import annotations

import numpy as np
from bokeh.layouts import gridplot
from bokeh.models import ColorBar, ColumnDataSource, HoverTool, LinearColorMapper
from bokeh.palettes import Category10_10, Viridis256
from bokeh.plotting import figure

from aerokit.analysis.aeromap import aero_map, combined_map, element_curves, element_title
from aerokit.core.contract.aero import COMPONENTS
from aerokit.core.results.record import Result

from .interactive_data import legend


def aero_elements(result: Result):
    """Fig. 7: each aero-map element's increments over its range (None without an aero map)."""
    amap = aero_map(result)
    if amap is None or not amap.elements:
        return None
    figs = []
    for e in amap.elements.values():
        angle, curves = element_curves(e)
        f = figure(width=420, height=300, title=element_title(e), tools="pan,wheel_zoom,box_zoom,reset,save",
                   x_axis_label=f"angle ({e.unit})", y_axis_label="coefficient increment (-)")
        src = ColumnDataSource({"angle": angle, **curves})
        for comp in curves:
            f.line("angle", comp, source=src, line_color=Category10_10[COMPONENTS.index(comp) % 10], line_width=1.8,
                   legend_label=f"Δ{comp}")
        f.add_tools(HoverTool(tooltips=[("angle", f"@angle{{0.0}} {e.unit}"),
                                        *[(f"Δ{c}", f"@{c}{{0.0000}}") for c in curves]], mode="vline",
                              renderers=[f.renderers[-1]]))
        legend(f)
        figs.append(f)
    return gridplot(figs, ncols=2, toolbar_location="right", merge_tools=True)


def aero_combined(result: Result):
    """Fig. 8: downforce coefficient, rear share of downforce and drag over symmetric front and rear
    wing angles (None when the map has no front and rear wings); hover reads the value."""
    amap = aero_map(result)
    cm = combined_map(amap) if amap is not None else None
    if cm is None:
        return None
    figs = []
    for data, name in ((cm.CDF, "downforce coefficient -C_L (-)"), (cm.balance, "rear share of downforce (-)"),
                       (cm.CD, "drag coefficient C_D (-)")):
        f0, f1, r0, r1 = cm.front[0], cm.front[-1], cm.rear[0], cm.rear[-1]
        f = figure(width=380, height=340, title=name, x_range=(f0, f1), y_range=(r0, r1),
                   tools="pan,wheel_zoom,box_zoom,reset,save",
                   x_axis_label=f"front wing angle ({'+'.join(cm.front_names)}, deg)",
                   y_axis_label=f"rear wing angle ({'+'.join(cm.rear_names)}, deg)")
        mapper = LinearColorMapper(palette=Viridis256, low=float(np.min(data)), high=float(np.max(data)))
        img = f.image(image=[np.asarray(data, float)], x=f0, y=r0, dw=f1 - f0, dh=r1 - r0, color_mapper=mapper)
        f.add_layout(ColorBar(color_mapper=mapper, width=10), "right")
        f.add_tools(HoverTool(renderers=[img], tooltips=[("front", "$x{0.0} deg"), ("rear", "$y{0.0} deg"),
                                                         ("value", "@image{0.0000}")]))
        figs.append(f)
    return gridplot([figs], toolbar_location="right", merge_tools=True)


