"""Tracks from CSV centre lines: x, y, width to the right edge, width to the left edge (metres).

The format of the TUM racetrack database: an optional header comment line, then one row per
centre-line point of a closed loop (the last point connects back to the first).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from aerokit import Track, TrackError, TrackInfo, TrackSource, hookimpl
from aerokit.core.track import CentrelineTrack

MAX_SPACING = 25.0  # m between consecutive points; coarser lines cannot describe corners


def read_centreline(path: Path, *, repair: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]:
    """Read and check a centre-line CSV; raise TrackError naming the file, row and fix.

    With ``repair``, a few bad rows are fixed instead (at most a twentieth of them): rows with
    the wrong number of columns, text or NaN are dropped, a width <= 0 is replaced by its
    neighbours' mean, a point repeating the previous one is dropped. The fourth return value
    lists every change. An open, self-crossing or too coarse line is never repaired.
    """
    rows: list[list[float]] = []
    problems = []
    notes: list[str] = []
    bad_width: list[tuple[int, int, int]] = []  # (row index, column, line number)
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise TrackError(f"{path}: cannot read the track file: {exc}") from None
    hint = "" if repair else " (or rerun with --repair to drop or fix a few such rows)"
    for lineno, line in enumerate(lines, start=1):
        text = line.strip()
        if not text or text.startswith("#"):
            continue
        parts = [p.strip() for p in text.split(",")]
        if len(parts) != 4:
            msg = f"{path}:{lineno}: expected 4 columns x_m, y_m, w_tr_right_m, w_tr_left_m (got {len(parts)})"
            (notes.append(f"line {lineno} dropped: {len(parts)} columns") if repair else problems.append(msg))
            continue
        try:
            vals = [float(p) for p in parts]
        except ValueError:
            if not rows and not problems and not notes:
                continue  # a header line without '#'
            msg = f"{path}:{lineno}: not a number in {text!r}"
            (notes.append(f"line {lineno} dropped: not a number") if repair else problems.append(msg))
            continue
        if not np.all(np.isfinite(vals)):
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
            break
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
    data = np.array(rows)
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
    crossing = first_crossing(xy)
    if crossing is not None:
        i, j = crossing
        raise TrackError(f"{path}: the centre line crosses itself: the segment from point {i + 1} to {i + 2} "
                         f"crosses the one from point {j + 1} to {j + 2} (near x = {xy[i, 0]:.0f} m, "
                         f"y = {xy[i, 1]:.0f} m); a circuit must be a simple closed loop (check the point order)")
    return xy, data[:, 2], data[:, 3], notes


def first_crossing(xy: np.ndarray, chunk: int = 256) -> tuple[int, int] | None:
    """The first pair (i, j), i < j, of non-adjacent segments of the closed polyline ``xy`` that cross."""
    a = xy
    b = np.roll(xy, -1, axis=0)
    n = len(xy)

    def orient(p, q, r):
        return np.sign((q[..., 0] - p[..., 0]) * (r[..., 1] - p[..., 1]) - (q[..., 1] - p[..., 1]) * (r[..., 0] - p[..., 0]))

    for start in range(0, n, chunk):
        i = np.arange(start, min(start + chunk, n))[:, None]
        j = np.arange(n)[None, :]
        pa, pb, qa, qb = a[i], b[i], a[j], b[j]
        pa, pb = np.broadcast_to(pa, (i.size, n, 2)), np.broadcast_to(pb, (i.size, n, 2))
        qa, qb = np.broadcast_to(qa, (i.size, n, 2)), np.broadcast_to(qb, (i.size, n, 2))
        cross = ((orient(pa, pb, qa) * orient(pa, pb, qb) < 0) & (orient(qa, qb, pa) * orient(qa, qb, pb) < 0))
        adjacent = (np.abs(i - j) <= 1) | ((i == 0) & (j == n - 1)) | ((j == 0) & (i == n - 1)) | (j <= i)
        hit = np.argwhere(cross & ~adjacent)
        if hit.size:
            k = hit[0]
            return int(i[k[0], 0]), int(k[1])
    return None


def _candidates(ref: str, search_path: Sequence[Path]) -> list[Path]:
    out = []
    for folder in search_path:
        if not folder.is_dir():
            continue
        for f in sorted(folder.iterdir()):
            if f.suffix.lower() == ".csv" and f.stem.lower() == ref.lower():
                out.append(f)
    return out


class CSVTrackSource(TrackSource):
    summary = "closed centre lines from CSV files (x, y, right width, left width) on the track search path"

    def available(self, search_path: Sequence[Path]) -> list[TrackInfo]:
        found = []
        for folder in search_path:
            if folder.is_dir():
                for f in sorted(folder.glob("*.csv")):
                    found.append(TrackInfo(name=f.stem, source="csv_track", location=str(f)))
        return found

    def open(self, ref: str, search_path: Sequence[Path], *, smoothing: float, repair: bool = False) -> Track | None:
        path = Path(ref).expanduser()
        if path.suffix.lower() == ".csv" or path.is_file():
            if not path.is_file():
                return None
        else:
            cands = _candidates(ref, search_path)
            if not cands:
                return None
            path = cands[0]
        xy, wr, wl, notes = read_centreline(path, repair=repair)
        sectors = _read_sectors(path)
        track = CentrelineTrack(name=path.stem, xy=xy, width_right=wr, width_left=wl, smoothing=smoothing,
                                sectors=sectors, origin=str(path.resolve()))
        track.repairs = tuple(f"{path.name}: {n}" for n in notes)
        return track

    def searched(self, ref: str, search_path: Sequence[Path]) -> list[str]:
        path = Path(ref).expanduser()
        if path.suffix.lower() == ".csv":
            return [f"{path.resolve()} (no such file)"]
        return [f"{p}{'' if p.is_dir() else ' (folder does not exist)'}: no {ref}.csv" for p in search_path]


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
