"""Which pending point of a sweep to solve next, and from which solved point."""

from __future__ import annotations

import math
from collections.abc import Sequence

from .spec import SweepPoint, SweepSpec, _canonical


class Planner:
    """Which pending point to solve next, and from which solved point.

    Warm start from the nearest solved point of the same (configuration, track) group, the
    distance being the swept values' differences over each value's range; a group with no solved
    point starts cold (a second cold start only when a worker would otherwise wait), from the
    point farthest from those already running.

    Each pending point keeps its nearest solved point so far, updated with the points solved
    since the last call, so a sweep of n points costs O(n^2) distances, not O(n^3). Ties go to
    the pending point, then the solved point, that comes first in the sweep's order.
    """

    def __init__(self, spec: SweepSpec, points: Sequence[SweepPoint], rows: dict[str, dict]):
        self.warm = spec.warm_start
        self.rows = rows
        self.points = list(points)
        self.pending = [p for p in points if rows[p.id]["status"] == "pending"]
        self.running: list[SweepPoint] = []
        self._order = {p.id: i for i, p in enumerate(self.points)}
        self._seen: set[str] = set()  # solved points taken into account in _best
        self._best: dict[str, tuple[float, int]] = {}  # pending id -> (distance, order of the nearest solved)
        self.spans = {}  # per axis: the range of each component (keys joined by '+' have several)
        for key, vals in spec.parameters:
            cols = list(zip(*vals)) if "+" in key else [vals]
            spans = []
            for col in cols:
                nums = [v for v in col if isinstance(v, (int, float)) and not isinstance(v, bool)]
                spans.append((max(nums) - min(nums)) if len(nums) == len(col) and len(nums) > 1 else None)
            self.spans[key] = spans

    def distance(self, a: SweepPoint, b: SweepPoint) -> float:
        if a.group != b.group:
            return math.inf
        out = 0.0
        for (key, va), (_, vb) in zip(a.values, b.values):
            pairs = list(zip(va, vb)) if "+" in key else [(va, vb)]
            parts = [abs(x - y) / span if span else float(_canonical(x) != _canonical(y))
                     for span, (x, y) in zip(self.spans.get(key, [None]), pairs)]
            out += sum(parts) / len(parts)  # an axis counts once, however many keys move along it
        return out

    def next(self) -> tuple[SweepPoint, dict | None] | None:
        if not self.pending:
            return None
        choice, seed = self.pending[0], None
        if self.warm:
            new = [q for q in self.points if q.id not in self._seen and self.rows[q.id].get("status") == "ok"]
            self._seen.update(q.id for q in new)
            for p in self.pending:
                best = self._best.get(p.id, (math.inf, -1))
                for q in new:
                    cand = (self.distance(p, q), self._order[q.id])
                    if cand[0] < math.inf and (best[1] < 0 or cand < best):
                        best = cand
                self._best[p.id] = best
            near = min(self.pending, key=lambda p: (self._best[p.id][0], self._order[p.id]))
            dist, at = self._best[near.id]
            if at >= 0 and dist < math.inf:
                choice, seed = near, dict(self.rows[self.points[at].id])
            else:  # cold: the pending point farthest from the running ones of its group
                choice = max(self.pending, key=lambda p: min((self.distance(p, r) for r in self.running),
                                                             default=math.inf))
        self.pending.remove(choice)
        self.running.append(choice)
        return choice, seed

    def done(self, p: SweepPoint) -> None:
        self.running.remove(p)
