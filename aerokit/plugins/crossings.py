"""Where a closed centre line crosses itself, and which crossings are bridges.

Found in O(n log n) with a uniform grid (:func:`crossing_pairs`); judged by :func:`check_crossings`
(docs/modelling-choices.md, "Crossings (bridges)"): a crossing between parts of the lap far apart
along it, at a wide angle, is a bridge; any other crossing is a fold and is refused.
"""

from __future__ import annotations

import numpy as np

from aerokit import TrackError

#: a crossing is a bridge only between parts of the lap at least this far apart along it (m), both ways
BRIDGE_SEPARATION = 100.0
#: ... and only where the two centre lines cross at least this steeply (deg); a graze is a fold
BRIDGE_ANGLE = 20.0


def _geometry(xy: np.ndarray, pairs: np.ndarray) -> dict[str, np.ndarray]:
    """For crossing segment pairs (i, j): the distances along the lap of the crossing point on each
    (m), how far apart the segments are along it (the shorter way round), the angle (deg) and the point."""
    d = np.diff(np.vstack([xy, xy[:1]]), axis=0)
    seg = np.hypot(d[:, 0], d[:, 1])
    s = np.concatenate([[0.0], np.cumsum(seg)])
    length = s[-1]
    i, j = pairs[:, 0], pairs[:, 1]
    # the crossing point: xy[i] + u d[i] = xy[j] + v d[j]
    cross = d[i, 0] * d[j, 1] - d[i, 1] * d[j, 0]
    r = xy[j] - xy[i]
    safe = np.where(cross == 0, 1.0, cross)
    u = np.clip((r[:, 0] * d[j, 1] - r[:, 1] * d[j, 0]) / safe, 0.0, 1.0)
    v = np.clip((r[:, 0] * d[i, 1] - r[:, 1] * d[i, 0]) / safe, 0.0, 1.0)
    s_i, s_j = s[i] + u * seg[i], s[j] + v * seg[j]
    gap = np.abs(s[j] - s[i])  # the rule measures from the segments' starts
    cos = np.abs(np.sum(d[i] * d[j], axis=1)) / (seg[i] * seg[j])
    return {"s_i": s_i, "s_j": s_j, "apart": np.minimum(gap, length - gap),
            "angle": np.degrees(np.arccos(np.clip(cos, 0.0, 1.0))), "point": xy[i] + u[:, None] * d[i]}


def check_crossings(path, xy: np.ndarray, bridges: int | None = 0, *,
                    declared: str = "the file") -> list[tuple[int, int]]:
    """Refuse a centre line that crosses itself, except over bridges; return the bridges' segment pairs.

    A crossing is a bridge when the two parts of the lap are at least BRIDGE_SEPARATION apart
    along it (both ways round) and cross at BRIDGE_ANGLE or more: a figure of eight over a
    bridge. A line folding back on itself (points out of order, a loop of a few points) crosses
    near itself or at a grazing angle and is refused with the message a simple loop gets.
    ``bridges``: the number declared (by ``declared``, e.g. "the file"); more crossings are
    refused, and 0 refuses every crossing. None: none declared, every crossing that is a bridge
    is accepted (the caller warns with :func:`bridge_warning`). Segment pairs through one point
    (a crossing at a vertex) count once (docs/modelling-choices.md, "Crossings").
    """
    pairs = crossing_pairs(xy)
    if not pairs.size:
        return []
    n = len(xy)
    geo = _geometry(np.asarray(xy, float), pairs)
    apart, angle = geo["apart"], geo["angle"]
    clean = (apart >= BRIDGE_SEPARATION) & (angle >= BRIDGE_ANGLE)
    distinct: list[tuple[int, int]] = []
    for a, b in pairs[clean].tolist():
        if not any(min(abs(a - p), n - abs(a - p)) <= 2 and min(abs(b - q), n - abs(b - q)) <= 2 for p, q in distinct):
            distinct.append((a, b))
    bad = np.flatnonzero(~clean)
    if not bad.size and (bridges is None or len(distinct) <= bridges):
        return distinct
    k = int(bad[0]) if bad.size else 0
    a, b = (int(v) for v in pairs[k])
    why = ""
    if not bridges and not bad.size:  # bridges = 0 declared: say what the crossings would be
        why = (f"; it crosses like a bridge ({apart[k]:.0f} m apart along the lap, at {angle[k]:.0f} deg), but "
               f"{declared} declares no bridges (bridges = 0)")
    elif bridges and bad.size:
        why = (f"; it is not a bridge: the two parts are {apart[k]:.0f} m apart along the lap (a bridge needs "
               f"{BRIDGE_SEPARATION:.0f} m) and cross at {angle[k]:.0f} deg (a bridge needs {BRIDGE_ANGLE:.0f})")
    elif bridges:
        why = f"; {declared} declares {bridges} bridge(s) but the line crosses itself {len(distinct)} times"
    raise TrackError(f"{path}: the centre line crosses itself: the segment from point {a + 1} to {a + 2} "
                     f"crosses the one from point {b + 1} to {b + 2} (near x = {xy[a, 0]:.0f} m, "
                     f"y = {xy[a, 1]:.0f} m); a circuit must be a simple closed loop (check the point order)"
                     + why)


def bridge_warning(path, xy: np.ndarray, bridges: list[tuple[int, int]], how: str) -> str:
    """The warning for ``bridges`` taken as bridges without being declared: each crossing's place, its
    distances along the lap, angle and separation; ``how`` says how to declare them."""
    geo = _geometry(np.asarray(xy, float), np.array(bridges, dtype=np.int64).reshape(-1, 2))
    where = [f"points {a + 1}-{a + 2} over {b + 1}-{b + 2} near x = {p[0]:.0f} m, y = {p[1]:.0f} m "
             f"(s = {si:.0f} m and {sj:.0f} m, {ap:.0f} m apart along the lap, at {ang:.0f} deg)"
             for (a, b), p, si, sj, ap, ang in zip(bridges, geo["point"], geo["s_i"], geo["s_j"], geo["apart"],
                                                    geo["angle"])]
    count = "once, taken as a bridge" if len(bridges) == 1 else f"{len(bridges)} times, each taken as a bridge"
    return (f"{path}: the centre line crosses itself {count}: " + "; ".join(where)
            + f". Declare {'it' if len(bridges) == 1 else 'them'} ({how}) and this warning goes")


def first_crossing(xy: np.ndarray, max_pairs: int = 4_000_000) -> tuple[int, int] | None:
    """The first pair (i, j), i < j, of non-adjacent segments of the closed polyline ``xy`` that cross.

    Smallest i, then smallest j, of :func:`crossing_pairs`.
    """
    pairs = crossing_pairs(xy, max_pairs)
    if not pairs.size:
        return None
    key = (pairs[:, 0] * len(xy) + pairs[:, 1]).min()
    return int(key // len(xy)), int(key % len(xy))


def crossing_pairs(xy: np.ndarray, max_pairs: int = 4_000_000) -> np.ndarray:
    """Every pair (i, j), i < j, of non-adjacent segments of the closed polyline ``xy`` that cross, (k, 2), sorted.

    Segment i runs from point i to point i + 1 (the last back to the first); "first" is the
    smallest i, then the smallest j, as a test of every pair would find. Two segments cross when
    each one's ends lie on opposite sides of the other's line, a point on a line counting as on
    its left (:func:`_orient`): a line through a point of the other crosses it once, one that
    touches it and turns back crosses twice (it is no simple loop either), collinear ones never.
    Only segments that share a cell of a uniform grid (cells twice the mean segment) are tested,
    so the work grows with n log n (the sort) for a line of even spacing, not with n^2;
    ``max_pairs`` bounds the memory of one batch of candidate pairs.
    """
    xy = np.asarray(xy, float)
    n = len(xy)
    if n < 4:
        return np.zeros((0, 2), np.int64)
    a = xy
    b = np.roll(xy, -1, axis=0)
    d = b - a
    length = np.hypot(d[:, 0], d[:, 1])
    # at most 2**30 cells a side, so that a cell's number fits in an int64
    cell = max(2.0 * float(length.sum()) / n, float(np.ptp(xy, axis=0).max()) / 2 ** 30, 1e-12)
    # each segment is cut into pieces no longer than 0.9 cell, whose bounding boxes span at most
    # 2 x 2 cells; two segments that cross share the cell of their crossing point
    k = np.maximum(np.ceil(length / (0.9 * cell)).astype(np.int64), 1)
    seg = np.repeat(np.arange(n), k)
    part = np.arange(seg.size) - np.repeat(np.cumsum(k) - k, k)
    p = a[seg] + (part / k[seg])[:, None] * d[seg]
    q = a[seg] + ((part + 1) / k[seg])[:, None] * d[seg]
    origin = xy.min(axis=0)
    lo = np.floor((np.minimum(p, q) - origin) / cell).astype(np.int64)
    hi = np.floor((np.maximum(p, q) - origin) / cell).astype(np.int64)
    del p, q, part
    ny = int(hi[:, 1].max()) + 2
    cells, segs = [], []
    for dx in (0, 1):
        for dy in (0, 1):
            ok = (lo[:, 0] + dx <= hi[:, 0]) & (lo[:, 1] + dy <= hi[:, 1])
            cells.append((lo[ok, 0] + dx) * ny + lo[ok, 1] + dy)
            segs.append(seg[ok])
    cell_id = np.concatenate(cells)
    seg_id = np.concatenate(segs)
    order = np.lexsort((seg_id, cell_id))
    cell_id, seg_id = cell_id[order], seg_id[order]
    keep = np.ones(cell_id.size, bool)
    keep[1:] = (cell_id[1:] != cell_id[:-1]) | (seg_id[1:] != seg_id[:-1])
    cell_id, seg_id = cell_id[keep], seg_id[keep]
    # pairs of entries in one cell: entry e pairs with e+1 .. end of its cell - 1
    starts = np.flatnonzero(np.r_[True, cell_id[1:] != cell_id[:-1]])
    ends = np.r_[starts[1:], cell_id.size]
    end_of = np.repeat(ends, ends - starts)
    count = end_of - np.arange(cell_id.size) - 1
    found = []
    cum = np.cumsum(count)
    e0 = 0
    while e0 < cell_id.size:
        base = cum[e0 - 1] if e0 else 0
        e1 = int(np.searchsorted(cum, base + max_pairs, side="right"))
        e1 = max(e1, e0 + 1)
        c = count[e0:e1]
        ii = np.repeat(np.arange(e0, e1), c)
        jj = ii + 1 + (np.arange(ii.size) - np.repeat(np.cumsum(c) - c, c))
        si, sj = seg_id[ii], seg_id[jj]
        i, j = np.minimum(si, sj), np.maximum(si, sj)
        far = (j - i > 1) & ~((i == 0) & (j == n - 1))
        i, j = i[far], j[far]
        hit = _crosses(a[i], b[i], a[j], b[j])
        found.append(i[hit] * n + j[hit])
        e0 = e1
    keys = np.unique(np.concatenate(found)) if found else np.zeros(0, np.int64)
    return np.column_stack([keys // n, keys % n]).astype(np.int64)


def _orient(p, q, r):
    """The side of line p-q that r is on, +1 or -1: a point on the line counts as on the left (+1), as if
    moved off it by a hair, so a line crossing another exactly at one of its points crosses once."""
    side = np.sign((q[:, 0] - p[:, 0]) * (r[:, 1] - p[:, 1]) - (q[:, 1] - p[:, 1]) * (r[:, 0] - p[:, 0]))
    return np.where(side == 0, 1.0, side)


def _crosses(pa, pb, qa, qb):
    return (_orient(pa, pb, qa) * _orient(pa, pb, qb) < 0) & (_orient(qa, qb, pa) * _orient(qa, qb, pb) < 0)
