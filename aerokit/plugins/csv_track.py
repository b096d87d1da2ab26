"""Tracks from CSV centre lines: x, y, width to the right edge, width to the left edge (metres).

The format of the TUM racetrack database: an optional header comment line, then one row per
centre-line point of a closed loop (the last point connects back to the first). A comment line
``# bridges = N`` declares N bridges (docs/modelling-choices.md, "Crossings (bridges)"). Files are
read as :mod:`.track_files` says (regular files within its caps); messages name line numbers and
quote a cell only when the file is a track and the cell short, printable ASCII.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from aerokit import CentrelineTrack, Track, TrackError, TrackInfo, TrackSource, hookimpl

from .crossings import BRIDGE_ANGLE, BRIDGE_SEPARATION, bridge_warning, check_crossings, crossing_pairs, first_crossing
from .track_files import (MAX_POINTS, check_size, described, quoted, read_text, searched_for, track_file,
                          track_files)

__all__ = ["BRIDGE_ANGLE", "BRIDGE_SEPARATION", "MAX_SPACING", "CSVTrackSource", "check_crossings", "crossing_pairs",
           "declared_bridges", "first_crossing", "read_centreline", "searched_for", "track_file", "track_files"]

MAX_SPACING = 25.0  # m between consecutive points; coarser lines cannot describe corners


COLUMNS = "x_m, y_m, w_tr_right_m, w_tr_left_m"
FORMAT = (f"a track file is a CSV with one row per centre-line point of a closed loop, {COLUMNS} (metres), "
          "after an optional header line such as '# x_m,y_m,w_tr_right_m,w_tr_left_m'")


def read_centreline(path: Path, *, repair: bool = False, bridges: int | None = None,
                    warnings: list[str] | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]:
    """Read and check a centre-line CSV; raise TrackError naming the file, row and fix.

    With ``repair``, a few bad rows are fixed instead (at most a twentieth of them): rows with
    the wrong number of columns, text or NaN are dropped, a width <= 0 is replaced by its
    neighbours' mean, a point repeating the previous one is dropped. The fourth return value
    lists every change. An open, self-crossing or too coarse line is never repaired.

    ``bridges``: the bridges the run config declares (``track.bridges``), instead of the file's
    ``# bridges = N``; with neither, crossings that are bridges are accepted and a warning naming
    them is appended to ``warnings``.
    """
    text = read_text(path)
    lines = text.splitlines()
    if len(lines) > MAX_POINTS + 1:  # too many lines: count the rows before parsing them (one may be a header)
        rows = sum(1 for line in lines if line.strip() and not line.lstrip().startswith("#"))
        if rows > MAX_POINTS + 1:
            check_size(path, points=rows)
    hint = "" if repair else " (or rerun with --repair to drop or fix a few such rows)"
    notes: list[str] = []
    data = None if repair else _parse_clean(lines)
    if data is None:  # something to report or repair: row by row
        data, notes = _parse_rows(path, lines, repair, hint)
    declared = "the run config (track.bridges)" if bridges is not None else "the file"
    if bridges is None:
        bridges = declared_bridges(path, text)
    xy, wr, wl = _check_line(path, data, hint)
    found = check_crossings(path, xy, bridges, declared=declared)
    if found and bridges is None and warnings is not None:
        k = len(found)
        warnings.append(bridge_warning(path, xy, found, f"a line '# bridges = {k}' in the file, or bridges = {k} "
                                                        "in [track] of the run config"))
    return xy, wr, wl, notes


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
    """The rows line by line: every bad row is reported with its line number (or, with ``repair``, fixed).

    A bad cell is quoted only when the file is a track (at least 10 good rows) and the cell is
    short, printable ASCII (:func:`.track_files.quoted`): a file that is not a track is never shown.
    """
    rows: list[list[float]] = []
    problems: list[tuple[int, str, int, str]] = []  # (line, what, column, cell)
    notes: list[str] = []
    bad_width: list[tuple[int, int, int]] = []  # (row index, column, line number)
    first = True  # the first line that is neither blank nor a comment may be a header
    numbers = False  # some row, of any width, is numbers
    complete = True
    text_rows = 0
    for lineno, line in enumerate(lines, start=1):
        text = line.strip()
        if not text or text.startswith("#"):
            continue
        header_allowed, first = first, False
        parts = [p.strip() for p in text.split(",")]
        if len(parts) != 4:
            is_numbers = _numbers(parts)
            numbers |= is_numbers
            text_rows += not is_numbers
            what = f"expected 4 columns {COLUMNS} (got {len(parts)})"
            (notes.append(f"line {lineno} dropped: {len(parts)} columns") if repair
             else problems.append((lineno, what, 0, "")))
            continue
        try:
            vals = [float(p) for p in parts]
        except ValueError:
            if header_allowed:
                text_rows += 1
                continue  # a header line without '#'
            text_rows += 1
            col = next(i for i, p in enumerate(parts) if not _numbers([p]))
            (notes.append(f"line {lineno} dropped: not a number") if repair
             else problems.append((lineno, "not a number", col + 1, parts[col])))
            continue
        if not all(map(math.isfinite, vals)):
            col = next(i for i, v in enumerate(vals) if not math.isfinite(v))
            (notes.append(f"line {lineno} dropped: NaN or infinite value") if repair
             else problems.append((lineno, "NaN or infinite value", col + 1, parts[col])))
            continue
        if vals[2] <= 0 or vals[3] <= 0:
            if repair:
                for col in (2, 3):
                    if vals[col] <= 0:
                        bad_width.append((len(rows), col, lineno))
            else:
                problems.append((lineno, f"track widths must be > 0 m (got right {vals[2]:g}, left {vals[3]:g})",
                                 0, ""))
                continue
        rows.append(vals)
        if len(problems) > 20:
            complete = False
            break
    if not rows and not numbers and complete:
        found = ("the file is empty" if not lines else "it has only comments and blank lines" if not text_rows
                 else "one row of text" if text_rows == 1 else f"{text_rows} rows of text")
        raise TrackError(f"{path}: no numeric rows ({found}); {FORMAT}")
    if problems:
        track_like = len(rows) >= 10
        shown = [f"{path}:{lineno}: {what}" + _cell(col, cell, track_like) for lineno, what, col, cell in problems[:20]]
        more = "" if len(problems) <= 20 else "\n  ..."
        raise TrackError("track file has errors" + hint + ":\n  " + "\n  ".join(shown) + more)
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


def _cell(col: int, cell: str, track_like: bool) -> str:
    """Where a bad value is: its column, and the cell itself if :func:`.track_files.quoted` allows."""
    if not col:
        return ""
    text = quoted(cell) if track_like else None
    return f" in column {col}" + (f" ({text})" if text else "")


def _numbers(parts: list[str]) -> bool:
    try:
        [float(p) for p in parts]
    except ValueError:
        return False
    return True


def _check_line(path: Path, data: np.ndarray, hint: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Refuse a line of too many points, too long a lap, or an open, coincident or too coarse one;
    return x-y and the widths (the crossings are checked after)."""
    check_size(path, points=len(data))
    xy = data[:, :2]
    if np.allclose(xy[0], xy[-1]):
        data, xy = data[:-1], xy[:-1]  # the loop was closed explicitly
    seg = np.linalg.norm(np.diff(np.vstack([xy, xy[:1]]), axis=0), axis=1)
    check_size(path, length=float(seg.sum()))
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
    return xy, data[:, 2], data[:, 3]


_BRIDGES = re.compile(r"^[ \t]*#[ \t]*bridges[ \t]*[=:][ \t]*(\S+)[ \t]*\r?$", re.IGNORECASE | re.MULTILINE)


def declared_bridges(path: Path, text: str) -> int | None:
    """The number of bridges a CSV track's ``text`` declares in a comment line ``# bridges = N`` (None without one)."""
    m = _BRIDGES.search(text)
    if m is None:
        return None
    try:
        count = int(m.group(1))
    except ValueError:
        count = -1
    if count < 0:
        raise TrackError(f"{path}:{text.count(chr(10), 0, m.start()) + 1}: bridges must be a whole number >= 0 (got "
                         f"{described(m.group(1))})")
    return count


class CSVTrackSource(TrackSource):
    summary = "closed centre lines from CSV files (x, y, right width, left width) on the track search path"

    def available(self, search_path: Sequence[Path]) -> list[TrackInfo]:
        return [TrackInfo(name=f.stem, source="csv_track", location=str(f)) for f in track_files(search_path, ".csv")]

    def open(self, ref: str, search_path: Sequence[Path], *, smoothing: float, repair: bool = False,
             bridges: int | None = None) -> Track | None:
        path = track_file(ref, search_path, ".csv", any_existing=True, others=(".xml",))  # ribbon_xml's
        if path is None:
            return None
        warnings: list[str] = []
        xy, wr, wl, notes = read_centreline(path, repair=repair, bridges=bridges, warnings=warnings)
        sectors = _read_sectors(path)
        track = CentrelineTrack(name=path.stem, xy=xy, width_right=wr, width_left=wl, smoothing=smoothing,
                                sectors=sectors, origin=str(path.resolve()))
        track.repairs = tuple(f"{path.name}: {n}" for n in notes)
        track.warnings = tuple(w.replace(str(path), path.name, 1) for w in warnings)
        return track

    def searched(self, ref: str, search_path: Sequence[Path]) -> list[str]:
        return searched_for(ref, search_path, ".csv")


def _read_sectors(path: Path) -> tuple[float, ...]:
    """Sector boundaries from a sidecar ``<name>.sectors`` file: distances in metres, one per line."""
    side = path.with_suffix(".sectors")
    if not side.exists():
        return ()
    vals = []
    for lineno, line in enumerate(read_text(side).splitlines(), start=1):
        text = line.split("#")[0].strip()
        if not text:
            continue
        try:
            vals.append(float(text))
        except ValueError:
            raise TrackError(f"{side}:{lineno}: expected a distance in metres, got {described(text)}") from None
    return tuple(vals)


@hookimpl
def aerokit_register_tracks(registry):
    """Register the ``csv_track`` source."""
    registry.add_track_source("csv_track", CSVTrackSource())
