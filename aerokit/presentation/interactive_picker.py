"""The report's widgets for the trace stack (Bokeh): the channel picker and the runs' toggles.

The picker lists every channel of the runs (:mod:`.interactive_channels`) twice: in a box that
shows the stack in its order (type to search, × to drop a trace) and in one tab per group of
tick boxes (a tyre's channels in one column per wheel). Both stay in step; ticking a channel adds
its trace at the bottom of the stack, unticking drops it. One tick box per run, in the run's
colour, shows or hides that run in every figure.
"""

from __future__ import annotations

from bokeh.layouts import column, row
from bokeh.models import CheckboxGroup, CustomJS, Div, InlineStyleSheet, MultiChoice, TabPanel, Tabs

from .interactive_channels import WHEELS
from .interactive_data import ReportData
from .interactive_traces import MAX_SLOTS, STACK_JS, Stack

#: how many tick boxes one column of a tab holds
_PER_COLUMN = 9
#: the picker's and the run boxes' callback: bring the other in step, then lay out and fit the stack
_SYNC_JS = """
if (cb_obj !== picked) {
  const keys = gkeys[groups.indexOf(cb_obj)];
  const on = cb_obj.active.map(i => keys[i]);
  let v = picked.value.filter(k => !keys.includes(k) || on.includes(k));
  for (const k of on) if (!v.includes(k)) v.push(k);
  v = v.slice(0, slots.length);
  if (v.join('|') != picked.value.join('|')) { picked.value = v; return; }
}
const v = picked.value;
for (let g = 0; g < groups.length; g++) {
  const a = [];
  gkeys[g].forEach((k, i) => { if (v.includes(k)) a.push(i); });
  if (a.join() != groups[g].active.join()) groups[g].active = a;
}
const want = v.concat(order.filter(k => !v.includes(k)));
if (want.join('|') != picked.options.map(o => o[0]).join('|'))
  setTimeout(() => { picked.options = want.map(k => [k, optlabel[k]]); }, 0);
layout(); fit();
"""
_TOGGLE_JS = """
for (let j = 0; j < runs.length; j++) for (const r of tagged[j]) r.visible = toggles.active.includes(j);
layout(); fit();
"""


def run_toggles(d: ReportData) -> CheckboxGroup:
    """One tick box per run, its label underlined in the run's colour."""
    css = "".join(f".bk-input-group > label:nth-child({i + 1}) {{ border-bottom: 4px solid {r.colour}; "
                  f"margin-right: 1.2em; font-weight: 600; }}" for i, r in enumerate(d.runs))
    return CheckboxGroup(labels=[r.legend for r in d.runs], active=list(range(len(d.runs))), inline=True,
                         name="run_toggles", stylesheets=[InlineStyleSheet(css=css)])


def _tab(d: ReportData, group: str, picked: list[str], boxes: list, keys: list) -> TabPanel:
    """One group's tab: columns of tick boxes, a tyre's (or any per-wheel channel's) by wheel."""
    chans = [(k, c) for k, c in d.channels.items() if c.group == group]
    subs = [s for s in ("", *WHEELS) if any(c.sub == s for _, c in chans)]
    cols = []
    for sub in subs:
        mine = [(k, c) for k, c in chans if c.sub == sub]
        for i in range(0, len(mine), _PER_COLUMN):
            part = mine[i:i + _PER_COLUMN]
            box = CheckboxGroup(labels=[c.label for _, c in part], active=[j for j, (k, _) in enumerate(part)
                                                                            if k in picked],
                                name=f"pick_{group}_{sub}_{i}".replace(" ", "_"))
            boxes.append(box)
            keys.append([k for k, _ in part])
            head = Div(text=f"<b>{sub}</b>" if sub else "", height=16 if sub else 0)
            cols.append(column(head, box) if sub else box)
    return TabPanel(title=group, child=row(*cols))


def picker(d: ReportData, stack: Stack, picked: list[str], toggles: CheckboxGroup):
    """The channel picker (the stack's box above the tabs of tick boxes), connected to ``stack``."""
    label = {k: f"{c.group}: {c.label}" for k, c in d.channels.items()}
    order = [k for g in d.groups for k, c in d.channels.items() if c.group == g]
    first = picked + [k for k in order if k not in picked]  # the box shows its items in this order
    box = MultiChoice(options=[(k, label[k]) for k in first], value=picked,
                      max_items=MAX_SLOTS, title=f"traces (up to {MAX_SLOTS}; type to find a channel)",
                      sizing_mode="stretch_width", name="stack_picker")
    boxes: list = []
    keys: list = []
    tabs = Tabs(tabs=[_tab(d, g, picked, boxes, keys) for g in d.groups], name="channel_tabs",
                sizing_mode="stretch_width")
    sync = CustomJS(args={**stack.args(box, toggles), "groups": boxes, "gkeys": keys, "order": order,
                                "optlabel": label}, code=STACK_JS + _SYNC_JS)
    box.js_on_change("value", sync)
    for b in boxes:
        b.js_on_change("active", sync)
    return box, tabs


def connect_toggles(d: ReportData, stack: Stack, picked, toggles: CheckboxGroup, figures: list) -> None:
    """The run boxes show or hide each run's renderers in ``figures`` (tagged ``run:<key>``) and in the stack."""
    tagged = [[r for f in figures for r in f.renderers if run.tag in (r.tags or [])] for run in d.runs]
    toggles.js_on_change("active", CustomJS(args={**stack.args(picked, toggles), "tagged": tagged},
                                            code=STACK_JS + _TOGGLE_JS))
