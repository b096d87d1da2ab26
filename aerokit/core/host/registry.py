"""The registry plugins fill through the registration hooks, and lookups with helpful errors."""

from __future__ import annotations

from collections.abc import Sequence

import attrs

from ..contract.errors import PluginError
from ..contract.interfaces import Device, Powertrain, TrackSource, Tyre
from ..contract.laws import ControlLaw

KINDS = {"device": Device, "tyre": Tyre, "powertrain": Powertrain, "track": TrackSource, "law": ControlLaw}
DISABLE_ENV = "AEROKIT_DISABLE_PLUGINS"
PREFER_ENV = "AEROKIT_PLUGIN_PREFER"


@attrs.frozen(kw_only=True)
class Entry:
    kind: str
    name: str
    obj: object
    plugin: str  # name of the registering plugin (entry-point name)
    distribution: str
    version: str

    @property
    def summary(self) -> str:
        return getattr(self.obj, "summary", "") or ((getattr(self.obj, "__doc__", "") or "").strip().split("\n")[0])


class Registry:
    """Named components of each kind. One registry per plugin manager: no global state."""

    def __init__(self, *, disabled: dict[str, str] | None = None, prefer: tuple[str, ...] = ()):
        """:param disabled: disabled plugin names and how each was disabled (for lookup messages).
        :param prefer: distributions that win a component name two distributions register, in order."""
        self._entries: dict[tuple[str, str], Entry] = {}
        self._current: tuple[str, str, str] = ("?", "?", "?")
        self._disabled = dict(disabled or {})
        self._prefer = tuple(prefer)
        self._lost: list[str] = []
        self._failed: tuple[str, ...] = ()

    def note_failed(self, plugins: Sequence[str]) -> None:
        """The plugins (``name from distribution version``) that failed to load or register: a name
        no plugin registers may be one of theirs, and the lookup says so."""
        self._failed = tuple(plugins)

    @property
    def lost(self) -> tuple[str, ...]:
        """Components not registered because a preferred distribution registered the same name."""
        return tuple(self._lost)

    # called by the plugin manager around each plugin's registration hooks
    def _set_current(self, plugin: str, distribution: str, version: str) -> None:
        self._current = (plugin, distribution, version)

    def _snapshot(self) -> tuple[dict, list]:
        return dict(self._entries), list(self._lost)

    def _restore(self, saved: tuple[dict, list]) -> None:
        """Back to a snapshot: what a plugin whose hook raised had registered is gone."""
        self._entries, self._lost = dict(saved[0]), list(saved[1])

    def _add(self, kind: str, name: str, obj: object) -> None:
        base = KINDS[kind]
        plugin, dist, ver = self._current
        if not isinstance(name, str) or not name.isidentifier():
            raise PluginError(f"plugin {plugin!r} ({dist}) registered a {kind} with an invalid name {name!r}; "
                              "names must be identifiers")
        ok = isinstance(obj, base) if kind == "track" else isinstance(obj, type) and issubclass(obj, base)
        if not ok:
            raise PluginError(f"plugin {plugin!r} ({dist}) registered {kind} {name!r} as {obj!r}, "
                              f"which is not a {base.__name__}{' instance' if kind == 'track' else ' subclass'}")
        if kind != "track" and not attrs.has(getattr(obj, "Config", None)):
            raise PluginError(f"plugin {plugin!r} ({dist}): {kind} {name!r} has no attrs Config class")
        key = (kind, name)
        entry = Entry(kind=kind, name=name, obj=obj, plugin=plugin, distribution=dist, version=ver)
        if key in self._entries:
            old = self._entries[key]
            both = [old, entry]
            win = pick([(e.distribution, e.version) for e in both], self._prefer) \
                if old.distribution != dist else None
            if win is None:
                raise PluginError(f"two plugins claim the {kind} name {name!r}: {old.plugin!r} from distribution "
                                  f"{old.distribution} {old.version} and {plugin!r} from {dist} {ver}; "
                                  + resolve_hint((old.distribution, old.plugin), (dist, plugin)))
            loser = both[1 - win]
            self._lost.append(f"{loser.distribution}:{loser.plugin}'s {kind} {name!r} ({PREFER_ENV}="
                              f"{','.join(self._prefer)} chose {both[win].distribution}'s)")
            entry = both[win]
        self._entries[key] = entry

    def add_device(self, name: str, cls: type[Device]) -> None:
        self._add("device", name, cls)

    def add_tyre(self, name: str, cls: type[Tyre]) -> None:
        self._add("tyre", name, cls)

    def add_powertrain(self, name: str, cls: type[Powertrain]) -> None:
        self._add("powertrain", name, cls)

    def add_track_source(self, name: str, source: TrackSource) -> None:
        self._add("track", name, source)

    def add_law(self, name: str, cls: type[ControlLaw]) -> None:
        """Register a family of control laws (:class:`aerokit.ControlLaw`), e.g. ``table``."""
        self._add("law", name, cls)

    def entries(self, kind: str | None = None) -> list[Entry]:
        return sorted((e for e in self._entries.values() if kind is None or e.kind == kind),
                      key=lambda e: (e.kind, e.name))

    def names(self, kind: str) -> list[str]:
        return [e.name for e in self.entries(kind)]

    def entry(self, kind: str, name: str) -> Entry:
        try:
            return self._entries[(kind, name)]
        except KeyError:
            avail = ", ".join(self.names(kind)) or "(none installed)"
            how = self._disabled.get(name) or next((h for n, h in self._disabled.items()
                                                    if n.rpartition(":")[2] == name), None)
            if how is not None:
                raise PluginError(f"{kind} plugin {name!r} is disabled ({how}); undo that to use it. "
                                  f"Available: {avail}") from None
            off = ""
            if self._disabled:
                off = "; disabled, so not searched: " + ", ".join(f"{n} ({h})" for n, h in self._disabled.items())
            failed = ""
            if self._failed:
                failed = (f"; {', '.join(self._failed)} failed to load (see the warning above) and may be the plugin "
                          f"that registers {name!r}: fix it, or reinstall its distribution")
            raise PluginError(f"unknown {kind} plugin {name!r}; available: {avail}{off}{failed}") from None

    def get(self, kind: str, name: str):
        return self.entry(kind, name).obj


def resolve_hint(first: tuple[str, str], second: tuple[str, str]) -> str:
    """How to settle a name that the plugins ``first`` and ``second`` (distribution, plugin) both claim."""
    (d1, p1), (d2, p2) = first, second
    if d1 == d2:
        return f"disable one of them (--disable-plugin {p1} or {p2}, or {DISABLE_ENV})"
    return (f"choose one: {PREFER_ENV}={d1} (distributions in order of preference, comma-separated) or "
            f"--disable-plugin {d2}:{p2} (or {DISABLE_ENV}={d2}:{p2}) keeps {d1}'s; "
            f"{PREFER_ENV}={d2} or --disable-plugin {d1}:{p1} keeps {d2}'s")


def pick(candidates: list[tuple[str, str]], preferred: tuple[str, ...]) -> int | None:
    """Index of the (distribution, version) that ``preferred`` ranks first, or None if it ranks none."""
    ranks = [preferred.index(d) if d in preferred else len(preferred) for d, _ in candidates]
    best = min(ranks)
    return None if best == len(preferred) else ranks.index(best)
