"""Finding tracks: the search path, and asking each track source in turn."""

from __future__ import annotations

import inspect
import logging
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ..contract.errors import AerokitError, TrackError
from ..contract.interfaces import Track
from ..contract.road import FlattenedTrack
from .component_checks import track_problems
from .plugin_errors import plugin_error, raised_at
from .registry import Registry

TRACK_PATH_ENV = "AEROKIT_TRACK_PATH"
#: m; a longer lap is refused from any source (the file sources refuse it before fitting it, with
#: the same limit: aerokit.plugins.track_files.MAX_LENGTH)
MAX_LAP_LENGTH = 50_000.0

_log = logging.getLogger("aerokit.tracks")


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
               sectors: tuple[float, ...] | None = None, repair: bool = False, flat: bool = False,
               options: Mapping[str, Any] | None = None) -> Track:
    """Open track ``ref`` (a name or a file path) with the named source, or with the first that can.

    ``flat``: the track with its slope and banking set to zero (:class:`~..contract.road.FlattenedTrack`).

    ``options``: the track options a configuration sets for the source (``TrackConfig.source_options``:
    ``repair``, ``bridges``), passed to ``open()`` as keywords only when set; ``repair=True`` is one
    of them. A source whose ``open()`` takes no such keyword is asked without it, and refuses the
    track if it is its own (TrackError). What a source changed is ``track.repairs``; what it warns
    of (e.g. a crossing taken as a bridge), ``track.warnings``, also logged (aerokit.tracks).
    """
    opts = dict(options or {})
    if repair:
        opts["repair"] = True
    paths = search_path()
    entries = [registry.entry("track", source)] if source else registry.entries("track")
    looked: list[str] = []
    for entry in entries:
        taken = _keywords(entry.obj.open)
        given = {k: v for k, v in opts.items() if taken is None or k in taken}
        try:
            track = entry.obj.open(ref, paths, smoothing=smoothing, **given)
        except AerokitError:
            raise
        except Exception as exc:  # a bug of the source, not of the track file
            raise plugin_error(entry, f"track source {entry.name!r} (opening {ref!r})",
                               [f"open(ref, search_path, smoothing): raised {type(exc).__name__}: {exc} "
                                f"(at {raised_at(exc, type(entry.obj))}); expected a Track, None when {ref!r} is not "
                                "this source's, or a TrackError saying what is wrong with the file"]) from None
        if track is None:
            looked += [f"  {entry.name}: {w}" for w in entry.obj.searched(ref, paths)]
            continue
        refused = [k for k in opts if k not in given]
        if refused:
            raise TrackError(f"track source {entry.name} cannot repair tracks; fix the track file instead"
                             if refused[0] == "repair" else
                             f"track {ref!r} (source {entry.name}): track.{refused[0]} is not an option of this source "
                             f"(its open() takes no {refused[0]}); remove it from [track]")
        problems = track_problems(track)
        if problems:
            raise plugin_error(entry, f"track source {entry.name!r} (opening {ref!r})", problems)
        if not hasattr(track, "repairs"):
            track.repairs = ()
        if not hasattr(track, "warnings"):
            track.warnings = ()
        if not track.length <= MAX_LAP_LENGTH:
            raise TrackError(f"track {ref}: the lap is {track.length / 1000:.1f} km long; at most "
                             f"{MAX_LAP_LENGTH / 1000:.0f} km is allowed (the longest circuit raced by cars, the "
                             "Nordschleife, is 20.8 km)")
        for warning in track.warnings:
            _log.warning(warning)
        if flat and not track.is_flat():
            base, track = track, FlattenedTrack(track)
            track.warnings = tuple(base.warnings)
        if sectors is not None:
            bad = [s for s in sectors if not 0 < s < track.length]
            if bad or list(sectors) != sorted(sectors):
                raise TrackError(f"track {ref}: sector boundaries must be increasing distances inside "
                                 f"(0, {track.length:.1f}) m (got {list(sectors)})")
            track.sectors = tuple(float(s) for s in sectors)
        return track
    where = "\n".join(looked) or "  (no track source is installed)"
    raise TrackError(f"track {ref!r} not found. Looked in:\n{where}\n"
                     f"Set {TRACK_PATH_ENV} to a folder of track files, give a file path, or pick a generated "
                     "track (see `aerokit tracks`).")


def _keywords(method) -> set[str] | None:
    """The keyword arguments ``method`` takes (None: any, it has ``**kwargs``)."""
    try:
        params = inspect.signature(method).parameters.values()
    except (TypeError, ValueError):
        return set()
    if any(p.kind is p.VAR_KEYWORD for p in params):
        return None
    return {p.name for p in params if p.kind in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD)}
