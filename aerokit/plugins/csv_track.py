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


def read_centreline(path: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]:
    """Read and check a centre-line CSV; raise TrackError naming the file, row and fix."""
    rows = []
    problems = []
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise TrackError(f"{path}: cannot read the track file: {exc}") from None
    for lineno, line in enumerate(lines, start=1):
        text = line.strip()
        if not text or text.startswith("#"):
            continue
        parts = [p.strip() for p in text.split(",")]
        if len(parts) != 4:
            problems.append(f"{path}:{lineno}: expected 4 columns x_m, y_m, w_tr_right_m, w_tr_left_m "
                            f"(got {len(parts)})")
            continue
        try:
            vals = [float(p) for p in parts]
        except ValueError:
            if not rows and not problems:
                continue  # a header line without '#'
            problems.append(f"{path}:{lineno}: not a number in {text!r}")
            continue
        if not np.all(np.isfinite(vals)):
            problems.append(f"{path}:{lineno}: NaN or infinite value in {text!r}")
            continue
        if vals[2] <= 0 or vals[3] <= 0:
            problems.append(f"{path}:{lineno}: track widths must be > 0 m (got right {vals[2]:g}, left {vals[3]:g})")
            continue
        rows.append(vals)
        if len(problems) > 20:
            break
    if problems:
        more = "" if len(problems) <= 20 else "\n  ..."
        raise TrackError("track file has errors:\n  " + "\n  ".join(problems[:20]) + more)
    if len(rows) < 10:
        raise TrackError(f"{path}: only {len(rows)} centre-line points; a closed track needs at least 10")
    data = np.array(rows)
    xy = data[:, :2]
    if np.allclose(xy[0], xy[-1]):
        data, xy = data[:-1], xy[:-1]  # the loop was closed explicitly
    seg = np.linalg.norm(np.diff(np.vstack([xy, xy[:1]]), axis=0), axis=1)
    notes = []
    if np.any(seg < 1e-6):
        i = int(np.argmin(seg)) + 1
        raise TrackError(f"{path}: points {i} and {i + 1} coincide; remove the duplicate")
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

    def open(self, ref: str, search_path: Sequence[Path], *, smoothing: float) -> Track | None:
        path = Path(ref).expanduser()
        if path.suffix.lower() == ".csv" or path.is_file():
            if not path.is_file():
                return None
        else:
            cands = _candidates(ref, search_path)
            if not cands:
                return None
            path = cands[0]
        xy, wr, wl, _ = read_centreline(path)
        sectors = _read_sectors(path)
        return CentrelineTrack(name=path.stem, xy=xy, width_right=wr, width_left=wl, smoothing=smoothing,
                               sectors=sectors, origin=str(path.resolve()))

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
