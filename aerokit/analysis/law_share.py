"""How much of the open-loop gain a control law keeps (docs/control-laws.md): a run whose devices
follow laws against the static car and the same devices as free schedules (the open loop, the
upper bound a law can reach). share = (static lap - law lap) / (static lap - open-loop lap).

The three runs must be laps of one track on one grid: a share across tracks or meshes compares
nothing. A share is only given for converged, physically valid runs.
"""

from __future__ import annotations

from collections.abc import Sequence

import attrs

from aerokit.core.results.record import Result


@attrs.frozen(kw_only=True)
class LawShare:
    """The laps and gains (s) of the static, open-loop and law runs, and the share kept."""

    static: float
    open_loop: float
    law: float

    @property
    def open_gain(self) -> float:
        return self.static - self.open_loop

    @property
    def law_gain(self) -> float:
        return self.static - self.law

    @property
    def share(self) -> float | None:
        """law gain / open-loop gain; None when the open loop gains nothing (no share to keep)."""
        return self.law_gain / self.open_gain if self.open_gain > 1e-6 else None

    def as_dict(self) -> dict:
        return {"static_lap_s": self.static, "open_loop_lap_s": self.open_loop, "law_lap_s": self.law,
                "open_loop_gain_s": self.open_gain, "law_gain_s": self.law_gain, "share": self.share}


def law_share(law: Result, static: Result, open_loop: Result) -> LawShare:
    """The share of ``open_loop``'s gain over ``static`` that ``law`` keeps; ValueError naming the
    run and what differs when the three are not comparable."""
    runs = (("the law run", law), ("the static run", static), ("the open-loop run", open_loop))
    for what, r in runs:
        if not r.success:
            raise ValueError(f"{what} did not converge to a valid lap ({r.solver.return_status}"
                             f"{'; ' + r.invalid_reason if r.invalid_reason else ''}): it has no lap time to compare")
    for what, r in runs[1:]:
        if r.track.name != law.track.name or abs(r.track.length - law.track.length) > 1e-3:
            raise ValueError(f"{what} is a lap of {r.track.name} ({r.track.length:.1f} m), the law run of "
                             f"{law.track.name} ({law.track.length:.1f} m): compare laps of one track")
        if r.s.size != law.s.size or abs(float(r.s[-1]) - float(law.s[-1])) > 1e-6:
            raise ValueError(f"{what} has {r.s.size} points, the law run {law.s.size}: compare laps on one grid")
    if open_loop.laws:
        raise ValueError("the open-loop run has control laws itself: give the run whose devices are free schedules")
    if not law.laws:
        raise ValueError("the law run has no control law")
    return LawShare(static=static.laptime, open_loop=open_loop.laptime, law=law.laptime)


def open_loop_of(law: Result, others: Sequence[tuple[str, Result]]) -> tuple[str, Result] | None:
    """Among ``others``, the open loop of ``law``: the first converged run of the same track and
    grid with the same device controls and no laws, if any."""
    controls = set(law.groups.get("controls", ()))
    for name, r in others:
        if r is law or r.laws or not r.success or r.track.name != law.track.name or r.s.size != law.s.size:
            continue
        if set(r.groups.get("controls", ())) == controls:
            return name, r
    return None
