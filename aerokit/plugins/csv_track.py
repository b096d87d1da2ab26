"""Tracks from CSV centre lines: x, y, width to the right edge, width to the left edge (metres).

The format of the TUM racetrack database: an optional header comment line, then one row per
centre-line point of a closed loop (the last point connects back to the first).
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from aerokit import CentrelineTrack, Track, TrackError, TrackInfo, TrackSource, hookimpl

MAX_SPACING = 25.0  # m between consecutive points; coarser lines cannot describe corners


COLUMNS = "x_m, y_m, w_tr_right_m, w_tr_left_m"
FORMAT = (f"a track file is a CSV with one row per centre-line point of a closed loop, {COLUMNS} (metres), "
          "after an optional header line such as '# x_m,y_m,w_tr_right_m,w_tr_left_m'")


def read_centreline(path: Path, *, repair: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]:
    """Read and check a centre-line CSV; raise TrackError naming the file, row and fix.

    With ``repair``, a few bad rows are fixed instead (at most a twentieth of them): rows with
    the wrong number of columns, text or NaN are dropped, a width <= 0 is replaced by its
    neighbours' mean, a point repeating the previous one is dropped. The fourth return value
    lists every change. An open, self-crossing or too coarse line is never repaired.
    """
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise TrackError(f"{path}: cannot read the track file: {exc}") from None
    hint = "" if repair else " (or rerun with --repair to drop or fix a few such rows)"
    notes: list[str] = []
    data = None if repair else _parse_clean(lines)
    if data is None:  # something to report or repair: row by row
        data, notes = _parse_rows(path, lines, repair, hint)
    return _check_line(path, data, notes, hint)


def _parse_clean(lines: list[str]) -> np.ndarray | None:
    """All rows at once (numpy's C parser), or None if any row needs the row-by-row checks and their messages."""
    body = [line for line in lines if line.strip() and not line.lstrip().startswith("#")]
    if body and len(body[0].split(",")) == 4 and not _numbers(body[0].split(",")):
        body = body[1:]  # a header line without '#'
    if len(body) < 10:
        return None
    try:
        data = np.loadtxt(body, delimiter=",", ndmin=2, comments=None, dtype=float)
    except ValueError:
        return None
    if data.shape[1] != 4 or not np.isfinite(data).all() or (data[:, 2:] <= 0).any():
        return None
    return data


def _parse_rows(path: Path, lines: list[str], repair: bool, hint: str) -> tuple[np.ndarray, list[str]]:
    """The rows line by line: every bad row is reported with its line number (or, with ``repair``, fixed)."""
    rows: list[list[float]] = []
    problems = []
    notes: list[str] = []
    bad_width: list[tuple[int, int, int]] = []  # (row index, column, line number)
    first = True  # the first line that is neither blank nor a comment may be a header
    numbers = False  # some row, of any width, is numbers
    complete = True
    for lineno, line in enumerate(lines, start=1):
        text = line.strip()
        if not text or text.startswith("#"):
            continue
        header_allowed, first = first, False
        parts = [p.strip() for p in text.split(",")]
        if len(parts) != 4:
            numbers |= _numbers(parts)
            msg = f"{path}:{lineno}: expected 4 columns {COLUMNS} (got {len(parts)})"
            (notes.append(f"line {lineno} dropped: {len(parts)} columns") if repair else problems.append(msg))
            continue
        try:
            vals = [float(p) for p in parts]
        except ValueError:
            if header_allowed:
                continue  # a header line without '#'
            msg = f"{path}:{lineno}: not a number in {text!r}"
            (notes.append(f"line {lineno} dropped: not a number") if repair else problems.append(msg))
            continue
        if not all(map(math.isfinite, vals)):
            msg = f"{path}:{lineno}: NaN or infinite value in {text!r}"
            (notes.append(f"line {lineno} dropped: NaN or infinite value") if repair else problems.append(msg))
            continue
        if vals[2] <= 0 or vals[3] <= 0:
            if repair:
                for col in (2, 3):
                    if vals[col] <= 0:
                        bad_width.append((len(rows), col, lineno))
            else:
                problems.append(f"{path}:{lineno}: track widths must be > 0 m (got right {vals[2]:g}, "
                                f"left {vals[3]:g})")
                continue
        rows.append(vals)
        if len(problems) > 20:
            complete = False
            break
    if not rows and not numbers and complete:
        content = [line.strip() for line in lines if line.strip() and not line.strip().startswith("#")]
        found = ("the file is empty" if not lines else "it has only comments and blank lines" if not content
                 else f"one row of text, {content[0][:80]!r}" if len(content) == 1
                 else f"{len(content)} rows of text, the first {content[0][:80]!r}")
        raise TrackError(f"{path}: no numeric rows ({found}); {FORMAT}")
    if problems:
        more = "" if len(problems) <= 20 else "\n  ..."
        raise TrackError("track file has errors" + hint + ":\n  " + "\n  ".join(problems[:20]) + more)
    if len(rows) < 10:
        raise TrackError(f"{path}: only {len(rows)} centre-line points; a closed track needs at least 10")
    if repair:
        for i, col, lineno in bad_width:
            good = [rows[j][col] for j in (i - 1, (i + 1) % len(rows)) if rows[j][col] > 0]
            if not good:
                raise TrackError(f"{path}:{lineno}: cannot repair the width: its neighbours are not > 0 either")
            side = "right" if col == 2 else "left"
            notes.append(f"line {lineno}: {side} width {rows[i][col]:g} m replaced by {np.mean(good):.2f} m")
            rows[i][col] = float(np.mean(good))
        keep = [0] + [i for i in range(1, len(rows)) if rows[i][:2] != rows[i - 1][:2]]
        if len(keep) < len(rows):
            notes.append(f"{len(rows) - len(keep)} point(s) repeating the previous one dropped")
            rows = [rows[i] for i in keep]
        if len(notes) > max(len(rows) // 20, 1):
            raise TrackError(f"{path}: {len(notes)} problems is too many to repair (at most a twentieth of the "
                             "rows); fix the file: " + "; ".join(notes[:5]))
    return np.array(rows, dtype=float), notes


def _numbers(parts: list[str]) -> bool:
    try:
        [float(p) for p in parts]
    except ValueError:
        return False
    return True


def _check_line(path: Path, data: np.ndarray, notes: list[str], hint: str):
    """Refuse an open, coincident, too coarse or self-crossing centre line; return x-y, widths and notes."""
    xy = data[:, :2]
    if np.allclose(xy[0], xy[-1]):
        data, xy = data[:-1], xy[:-1]  # the loop was closed explicitly
    seg = np.linalg.norm(np.diff(np.vstack([xy, xy[:1]]), axis=0), axis=1)
    if np.any(seg < 1e-6):
        i = int(np.argmin(seg)) + 1
        raise TrackError(f"{path}: points {i} and {i + 1} coincide; remove the duplicate{hint}")
    typical = float(np.median(seg))
    if seg[-1] > 5 * typical and seg[-1] > MAX_SPACING:
        raise TrackError(f"{path}: the centre line is not closed: the last point is {seg[-1]:.0f} m from the "
                         f"first (points are {typical:.1f} m apart); tracks must be closed loops")
    if seg.max() > MAX_SPACING:
        i = int(np.argmax(seg))
        raise TrackError(f"{path}: points {i + 1} and {i + 2} are {seg.max():.0f} m apart; resample the centre "
                         f"line to at most {MAX_SPACING:.0f} m spacing")
    check_crossings(path, xy, declared_bridges(path))
    return xy, data[:, 2], data[:, 3], notes


#: a crossing is a bridge only between parts of the lap at least this far apart along it (m), both ways
BRIDGE_SEPARATION = 100.0
#: ... and only where the two centre lines cross at least this steeply (deg); a graze is a fold
BRIDGE_ANGLE = 20.0
_BRIDGES = re.compile(r"#\s*bridges\s*[=:]\s*(\S+)\s*$", re.IGNORECASE)


def declared_bridges(path: Path) -> int:
    """The number of bridges a CSV track declares in a comment line ``# bridges = N`` (default 0)."""
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError):
        return 0
    for lineno, line in enumerate(lines, start=1):
        m = _BRIDGES.match(line.strip())
        if m:
            try:
                count = int(m.group(1))
            except ValueError:
                count = -1
            if count < 0:
                raise TrackError(f"{path}:{lineno}: bridges must be a whole number >= 0 (got {m.group(1)!r})")
            return count
    return 0


def check_crossings(path, xy: np.ndarray, bridges: int = 0) -> list[tuple[int, int]]:
    """Refuse a centre line that crosses itself, except at up to ``bridges`` declared bridges.

    A crossing is a bridge when the two parts of the lap are at least BRIDGE_SEPARATION apart
    along it (both ways round) and cross at BRIDGE_ANGLE or more: a figure of eight over a
    bridge. A line folding back on itself (points out of order, a loop of a few points) crosses
    near itself or at a grazing angle and is refused with the message a simple loop gets.
    Returns the bridges' segment pairs (docs/modelling-choices.md, "Crossings").
    """
    pairs = crossing_pairs(xy)
    if not pairs.size:
        return []
    n = len(xy)
    seg = np.linalg.norm(np.diff(np.vstack([xy, xy[:1]]), axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    length = s[-1]
    i, j = pairs[:, 0], pairs[:, 1]
    gap = np.abs(s[j] - s[i])
    apart = np.minimum(gap, length - gap)
    d = np.diff(np.vstack([xy, xy[:1]]), axis=0)
    cos = np.abs(np.sum(d[i] * d[j], axis=1)) / (seg[i] * seg[j])
    angle = np.degrees(np.arccos(np.clip(cos, 0.0, 1.0)))
    clean = (apart >= BRIDGE_SEPARATION) & (angle >= BRIDGE_ANGLE)
    # pairs through one point (a crossing at a vertex) are one crossing
    distinct: list[tuple[int, int]] = []
    for a, b in pairs[clean].tolist():
        if not any(min(abs(a - p), n - abs(a - p)) <= 2 and min(abs(b - q), n - abs(b - q)) <= 2 for p, q in distinct):
            distinct.append((a, b))
    bad = np.flatnonzero(~clean)
    if bridges and not bad.size and len(distinct) <= bridges:
        return distinct
    k = int(bad[0]) if bad.size else 0
    a, b = (int(v) for v in pairs[k])
    why = ""
    if not bridges and not bad.size:  # every crossing would be a bridge: say how to declare them
        why = (f"; if it crosses over a bridge, declare it in the file (a line '# bridges = {len(distinct)}' in a CSV "
               "track, <bridges> in the header of an XML one)")
    elif bridges and bad.size:
        why = (f"; it is not a bridge: the two parts are {apart[k]:.0f} m apart along the lap (a bridge needs "
               f"{BRIDGE_SEPARATION:.0f} m) and cross at {angle[k]:.0f} deg (a bridge needs {BRIDGE_ANGLE:.0f})")
    elif bridges:
        why = f"; the file declares {bridges} bridge(s) but the line crosses itself {len(distinct)} times"
    raise TrackError(f"{path}: the centre line crosses itself: the segment from point {a + 1} to {a + 2} "
                     f"crosses the one from point {b + 1} to {b + 2} (near x = {xy[a, 0]:.0f} m, "
                     f"y = {xy[a, 1]:.0f} m); a circuit must be a simple closed loop (check the point order)"
                     + why)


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
    smallest i, then the smallest j, as a test of every pair would find. Only segments that share
    a cell of a uniform grid (cells twice the mean segment) are tested, so the work grows
    with n log n (the sort) for a line of even spacing, not with n^2; ``max_pairs`` bounds the
    memory of one batch of candidate pairs.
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
    return np.sign((q[:, 0] - p[:, 0]) * (r[:, 1] - p[:, 1]) - (q[:, 1] - p[:, 1]) * (r[:, 0] - p[:, 0]))


def _crosses(pa, pb, qa, qb):
    return (_orient(pa, pb, qa) * _orient(pa, pb, qb) < 0) & (_orient(qa, qb, pa) * _orient(qa, qb, pb) < 0)


def track_files(search_path: Sequence[Path], suffix: str) -> list[Path]:
    """Every ``*<suffix>`` file in the folders of ``search_path``, folder by folder, sorted by name."""
    return [f for folder in search_path if folder.is_dir() for f in sorted(folder.iterdir())
            if f.suffix.lower() == suffix]


def track_file(ref: str, search_path: Sequence[Path], suffix: str, *, any_existing: bool = False) -> Path | None:
    """The file a track reference names: ``ref`` itself when it ends in ``suffix`` (or, with
    ``any_existing``, is any existing file), else the first ``<ref><suffix>`` (case-insensitive) on
    ``search_path``; None when there is none."""
    path = Path(ref).expanduser()
    if path.suffix.lower() == suffix or (any_existing and path.is_file()):
        return path if path.is_file() else None
    return next((f for f in track_files(search_path, suffix) if f.stem.lower() == ref.lower()), None)


def searched_for(ref: str, search_path: Sequence[Path], suffix: str) -> list[str]:
    """Where :func:`track_file` looked for ``ref``, in words, for a missing-track message."""
    path = Path(ref).expanduser()
    if path.suffix.lower() == suffix:
        return [f"{path.resolve()} (no such file)"]
    return [f"{p}{'' if p.is_dir() else ' (folder does not exist)'}: no {ref}{suffix}" for p in search_path]


class CSVTrackSource(TrackSource):
    summary = "closed centre lines from CSV files (x, y, right width, left width) on the track search path"

    def available(self, search_path: Sequence[Path]) -> list[TrackInfo]:
        return [TrackInfo(name=f.stem, source="csv_track", location=str(f)) for f in track_files(search_path, ".csv")]

    def open(self, ref: str, search_path: Sequence[Path], *, smoothing: float, repair: bool = False) -> Track | None:
        path = track_file(ref, search_path, ".csv", any_existing=True)
        if path is None:
            return None
        xy, wr, wl, notes = read_centreline(path, repair=repair)
        sectors = _read_sectors(path)
        track = CentrelineTrack(name=path.stem, xy=xy, width_right=wr, width_left=wl, smoothing=smoothing,
                                sectors=sectors, origin=str(path.resolve()))
        track.repairs = tuple(f"{path.name}: {n}" for n in notes)
        return track

    def searched(self, ref: str, search_path: Sequence[Path]) -> list[str]:
        return searched_for(ref, search_path, ".csv")


def _read_sectors(path: Path) -> tuple[float, ...]:
    """Sector boundaries from a sidecar ``<name>.sectors`` file: distances in metres, one per line."""
    side = path.with_suffix(".sectors")
    if not side.is_file():
        return ()
    vals = []
    for lineno, line in enumerate(side.read_text(encoding="utf-8").splitlines(), start=1):
        text = line.split("#")[0].strip()
        if not text:
            continue
        try:
            vals.append(float(text))
        except ValueError:
            raise TrackError(f"{side}:{lineno}: expected a distance in metres, got {text!r}") from None
    return tuple(vals)


@hookimpl
def aerokit_register_tracks(registry):
    """Register the ``csv_track`` source."""
    registry.add_track_source("csv_track", CSVTrackSource())
