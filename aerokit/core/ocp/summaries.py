"""The lap summaries the components declare (:class:`~aerokit.core.contract.variables.Summary`):
resolved against each component's outputs and states when the model is built, then evaluated on
a solution. Nothing here knows a component or a channel by name: a powertrain's energy, a
device's integrated output and a state's extremes all pass through the same two functions."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import attrs
import numpy as np

from ..contract.errors import PluginError
from ..contract.variables import Output, StateSpec, Summary
from ..results.record import LapSummary

#: the unit of a time integral of a quantity in ``unit``
_INTEGRAL_UNITS = {"W": "J", "N": "N s", "-": "s", "1": "s"}


def integral_unit(unit: str) -> str:
    return _INTEGRAL_UNITS.get(unit, f"{unit} s")


@attrs.frozen(kw_only=True)
class SummarySpec:
    """A declared summary resolved to a channel of the result (its full name) and a shown unit."""

    component: str  # the name of the component that declared it
    name: str
    label: str
    channel: str  # the trajectory's name of the channel (a device's prefixed)
    take: str
    unit: str
    scale: float
    description: str


def _defaults(outputs: Sequence[Output], states: Sequence[StateSpec], named: set[str]) -> list[Summary]:
    """An integrated output's net integral, a state's start, end, least and largest value, for the
    channels no declared summary names."""
    out = [Summary(name=f"{o.name}_integral", channel=o.name, take="net", label=f"{o.name} over the lap",
                   description=o.description) for o in outputs if o.integrate and o.name not in named]
    for x in states:
        if x.name in named:
            continue
        unit = x.display_unit or x.unit
        scale = x.display_scale if x.display_unit else 1.0
        out += [Summary(name=f"{x.name}_{take}", channel=x.name, take=take, unit=unit, scale=scale,
                        label=f"{x.name} {words}", description=x.description)
                for take, words in (("start", "at the start"), ("end", "at the end"), ("min", "least"),
                                    ("max", "largest"))]
    return out


def resolve(component: str, prefix: str, declared: Sequence[Summary], outputs: Sequence[Output],
            states: Sequence[StateSpec]) -> list[SummarySpec]:
    """The summaries of one component: those it declares, then the defaults of its other channels.
    ``prefix``: how its channels are named in the result (a device's name and a dot)."""
    by_output = {o.name: o for o in outputs}
    by_state = {x.name: x for x in states}
    problems, names = [], set()
    for s in declared:
        if not isinstance(s, Summary):
            problems.append(f"summaries(): returned {type(s).__name__} {s!r}; expected aerokit.Summary records")
            continue
        if s.name in names:
            problems.append(f"summaries(): the name {s.name!r} is declared twice")
        names.add(s.name)
        o = by_output.get(s.channel)
        if o is None and s.channel not in by_state:
            problems.append(f"summaries(): {s.name!r} summarises {s.channel!r}, which is not one of its outputs or "
                            f"states ({', '.join(sorted([*by_output, *by_state])) or 'it has none'})")
        elif s.take in ("net", "positive", "negative") and (o is None or not o.integrate):
            problems.append(f"summaries(): {s.name!r} takes the {s.take} integral of {s.channel!r}, which is not an "
                            "output declared integrate=True")
    if problems:
        raise PluginError(f"component {component!r}: " + "; ".join(problems))
    specs = []
    for s in [*declared, *_defaults(outputs, states, {s.channel for s in declared})]:
        o = by_output.get(s.channel)
        base_unit = (o.unit if o is not None else by_state[s.channel].unit)
        unit = s.unit or (integral_unit(base_unit) if s.take in ("net", "positive", "negative") else base_unit)
        specs.append(SummarySpec(component=component, name=s.name, label=s.label or s.name, channel=prefix + s.channel,
                                 take=s.take, unit=unit, scale=s.scale,
                                 description=s.description or (o.description if o is not None
                                                               else by_state[s.channel].description)))
    return specs


def lap_summaries(specs: Sequence[SummarySpec], trajectory: Mapping, integrals: Mapping[str, dict],
                  mesh: Mapping[str, np.ndarray], dt: np.ndarray) -> tuple[LapSummary, ...]:
    """Evaluate ``specs`` on a solution: ``trajectory`` at the collocation points, ``integrals``
    (:func:`~.sample.lap_integrals`), ``mesh`` (the states at the mesh points, closed) and ``dt``
    the time each collocation point stands for (its quadrature weight times S_f)."""
    out = []
    for sp in specs:
        y = np.asarray(trajectory[sp.channel].values, float)
        at_mesh = np.asarray(mesh[sp.channel], float) if sp.channel in mesh else y
        if sp.take in ("net", "positive", "negative"):
            value = integrals[sp.channel][sp.take]
        elif sp.take == "start":
            value = at_mesh[0]
        elif sp.take == "end":
            value = at_mesh[-1]
        elif sp.take == "min":
            value = min(y.min(), at_mesh.min())
        elif sp.take == "max":
            value = max(y.max(), at_mesh.max())
        else:  # the time mean over the lap
            value = float(dt @ y / dt.sum())
        out.append(LapSummary(component=sp.component, name=sp.name, label=sp.label, value=float(value) * sp.scale + 0.0,
                              unit=sp.unit, channel=sp.channel, take=sp.take, description=sp.description,
                              scale=sp.scale))
    return tuple(out)
