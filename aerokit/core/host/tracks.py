"""Finding tracks: the search path, and asking each track source in turn."""

from __future__ import annotations

import os
from pathlib import Path

from ..contract.errors import AerokitError, TrackError
from ..contract.interfaces import Track
from ..contract.road import FlattenedTrack
from .component_checks import track_problems
from .plugin_errors import plugin_error, raised_at
from .registry import Registry

TRACK_PATH_ENV = "AEROKIT_TRACK_PATH"


def user_track_dir() -> Path:
    """The user data folder for tracks: $XDG_DATA_HOME/aerokit/tracks (default ~/.local/share/...)."""
    base = os.environ.get("XDG_DATA_HOME")
    return (Path(base) if base else Path.home() / ".local" / "share") / "aerokit" / "tracks"


def search_path() -> list[Path]:
    """Folders searched for tracks by name: $AEROKIT_TRACK_PATH (os.pathsep-separated), then the user folder."""
    paths = [Path(p).expanduser() for p in os.environ.get(TRACK_PATH_ENV, "").split(os.pathsep) if p.strip()]
    paths.append(user_track_dir())
    return paths


def open_track(registry: Registry, ref: str, *, source: str | None = None, smoothing: float = 5.0,
               sectors: tuple[float, ...] | None = None, repair: bool = False, flat: bool = False) -> Track:
    """Open track ``ref`` (a name or a file path) with the named source, or with the first that can.

    ``flat``: the track with its slope and banking set to zero (:class:`~..contract.road.FlattenedTrack`).

    ``repair`` is passed to sources only when asked for; what they changed is ``track.repairs``.
    """
    paths = search_path()
    entries = [registry.entry("track", source)] if source else registry.entries("track")
    looked: list[str] = []
    for entry in entries:
        try:
            if repair:
                try:
                    track = entry.obj.open(ref, paths, smoothing=smoothing, repair=True)
                except TypeError:
                    raise TrackError(f"track source {entry.name} cannot repair tracks; fix the track file instead") \
                        from None
            else:
                track = entry.obj.open(ref, paths, smoothing=smoothing)
        except AerokitError:
            raise
        except Exception as exc:  # a bug of the source, not of the track file
            raise plugin_error(entry, f"track source {entry.name!r} (opening {ref!r})",
                               [f"open(ref, search_path, smoothing): raised {type(exc).__name__}: {exc} "
                                f"(at {raised_at(exc, type(entry.obj))}); expected a Track, None when {ref!r} is not "
                                "this source's, or a TrackError saying what is wrong with the file"]) from None
        if track is not None:
            problems = track_problems(track)
            if problems:
                raise plugin_error(entry, f"track source {entry.name!r} (opening {ref!r})", problems)
        if track is not None and not hasattr(track, "repairs"):
            track.repairs = ()
        if track is not None:
            if flat and not track.is_flat():
                track = FlattenedTrack(track)
            if sectors is not None:
                bad = [s for s in sectors if not 0 < s < track.length]
                if bad or list(sectors) != sorted(sectors):
                    raise TrackError(f"track {ref}: sector boundaries must be increasing distances inside "
                                     f"(0, {track.length:.1f}) m (got {list(sectors)})")
                track.sectors = tuple(float(s) for s in sectors)
            return track
        looked += [f"  {entry.name}: {w}" for w in entry.obj.searched(ref, paths)]
    where = "\n".join(looked) or "  (no track source is installed)"
    raise TrackError(f"track {ref!r} not found. Looked in:\n{where}\n"
                     f"Set {TRACK_PATH_ENV} to a folder of track files, give a file path, or pick a generated "
                     "track (see `aerokit tracks`).")
