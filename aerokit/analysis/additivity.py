"""Do the gains of several additions to a car add up? For each run of a comparison whose devices
add to the baseline's exactly the union of what other runs add, one each (C4 plus torque
vectoring: C4's wings and the torque vectoring, each solved alone on top of the baseline), the
sum of those runs' single gains against its own (docs/active-systems.md).

A device is identified by its instance name and plugin; a gain is the baseline's lap minus the
run's (positive: faster). The finest decomposition is taken: runs that add fewest devices first.
Only converged, physically valid runs count.
"""

from __future__ import annotations

from collections.abc import Sequence

from aerokit.core.results.record import Result


def _devices(r: Result) -> frozenset:
    return frozenset((c.get("name"), c.get("plugin")) for c in r.components if c.get("kind") == "device")


def additivity(results: Sequence[tuple[str, Result]]) -> list[dict]:
    """Rows of ``configuration``, ``parts`` (the runs it is made of), ``single_gains_s``,
    ``sum_s``, ``combined_s``, ``interaction_s`` (combined - sum: > 0 the gains reinforce each
    other, < 0 they overlap) and ``share`` (combined / sum), for each run that is the union of
    two or more others; the first of ``results`` is the baseline."""
    if len(results) < 3:
        return []
    base_name, base = results[0]
    if not base.success:
        return []
    added = {name: _devices(r) - _devices(base) for name, r in results[1:] if r.success}
    laps = dict((name, r.laptime) for name, r in results)
    rows = []
    for name, mine in added.items():
        if not mine:
            continue
        parts, covered = [], frozenset()
        for other, theirs in sorted(added.items(), key=lambda kv: (len(kv[1]), kv[0])):
            if other != name and theirs and theirs < mine and not theirs & covered:
                parts.append(other)
                covered |= theirs
        if len(parts) < 2 or covered != mine:
            continue
        gains = [base.laptime - laps[p] for p in parts]
        combined = base.laptime - laps[name]
        total = sum(gains)
        rows.append({"configuration": name, "baseline": base_name, "parts": parts, "single_gains_s": gains,
                     "sum_s": total, "combined_s": combined, "interaction_s": combined - total,
                     "share": combined / total if abs(total) > 1e-9 else None})
    return rows
