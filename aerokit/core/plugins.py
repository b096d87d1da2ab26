"""Plugin discovery: entry points in the group ``aerokit``, loaded into a fresh pluggy manager.

Built-in and third-party plugins take exactly the same path. A plugin that fails to import or
to register is recorded (with its distribution and the error) and skipped; the rest load.
There is no module-level manager: every call builds a new one.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from importlib.metadata import EntryPoint, entry_points

import attrs
import pluggy

from . import hookspecs
from .errors import PluginError
from .registry import Registry

ENTRY_POINT_GROUP = "aerokit"
DISABLE_ENV = "AEROKIT_DISABLE_PLUGINS"
REGISTRATION_HOOKS = ("aerokit_register_devices", "aerokit_register_tyres", "aerokit_register_powertrains",
                      "aerokit_register_tracks")


@attrs.frozen(kw_only=True)
class PluginInfo:
    name: str
    distribution: str
    version: str
    module: str
    hooks: tuple[str, ...]


@attrs.frozen(kw_only=True)
class PluginFailure:
    name: str
    distribution: str
    version: str
    error: str


@attrs.frozen(kw_only=True, eq=False)
class PluginSet:
    """A loaded plugin manager, its registry, and what loaded or failed."""

    manager: pluggy.PluginManager
    registry: Registry
    plugins: tuple[PluginInfo, ...]
    failures: tuple[PluginFailure, ...]
    disabled: tuple[str, ...]

    def versions(self) -> dict[str, str]:
        return {p.name: f"{p.distribution} {p.version}" for p in self.plugins}


def _dist_of(ep: EntryPoint) -> tuple[str, str]:
    dist = getattr(ep, "dist", None)
    if dist is None:
        return "?", "?"
    return dist.metadata["Name"], dist.version


def disabled_from_env() -> tuple[str, ...]:
    raw = os.environ.get(DISABLE_ENV, "")
    return tuple(x.strip() for x in raw.split(",") if x.strip())


def make_plugin_manager(*, disabled: Iterable[str] = (), extra: Iterable[tuple[str, object]] = (),
                        use_entry_points: bool = True) -> PluginSet:
    """Build a plugin manager and registry.

    :param disabled: plugin (entry-point) names to skip, in addition to ``AEROKIT_DISABLE_PLUGINS``.
    :param extra: (name, object) plugins registered directly (tests, notebooks).
    :param use_entry_points: load the ``aerokit`` entry-point group.
    """
    from aerokit import PLUGIN_API_VERSION

    blocked = tuple(dict.fromkeys([*disabled_from_env(), *disabled]))
    pm = pluggy.PluginManager("aerokit")
    pm.add_hookspecs(hookspecs)
    for name in blocked:
        pm.set_blocked(name)
    dists: dict[str, tuple[str, str, str]] = {}
    failures: list[PluginFailure] = []
    eps = sorted(entry_points(group=ENTRY_POINT_GROUP), key=lambda e: (_dist_of(e)[0], e.name)) \
        if use_entry_points else []
    for ep in eps:
        dist, ver = _dist_of(ep)
        if pm.is_blocked(ep.name):
            continue
        if pm.get_plugin(ep.name) is not None:
            other = dists.get(ep.name, ("?", "?", "?"))
            failures.append(PluginFailure(name=ep.name, distribution=dist, version=ver,
                                          error=f"entry-point name {ep.name!r} is already used by {other[0]} {other[1]}"))
            continue
        try:
            obj = ep.load()
        except Exception as exc:  # a broken plugin must not take aerokit down
            failures.append(PluginFailure(name=ep.name, distribution=dist, version=ver,
                                          error=f"failed to import {ep.value}: {type(exc).__name__}: {exc}"))
            continue
        api = getattr(obj, "AEROKIT_PLUGIN_API", PLUGIN_API_VERSION)
        if api != PLUGIN_API_VERSION:
            failures.append(PluginFailure(name=ep.name, distribution=dist, version=ver,
                                          error=f"built for plugin API {api}, this aerokit provides "
                                                f"{PLUGIN_API_VERSION}; upgrade the plugin or aerokit"))
            continue
        try:
            pm.register(obj, name=ep.name)
        except Exception as exc:
            failures.append(PluginFailure(name=ep.name, distribution=dist, version=ver,
                                          error=f"could not be registered: {exc}"))
            continue
        dists[ep.name] = (dist, ver, ep.value)
    for name, obj in extra:
        pm.register(obj, name=name)
        dists[name] = ("(in-process)", "-", getattr(obj, "__name__", repr(obj)))
    try:
        pm.check_pending()
    except pluggy.PluginValidationError as exc:
        raise PluginError(f"a plugin implements a hook aerokit does not define: {exc}") from None

    registry = Registry()
    for hook_name in REGISTRATION_HOOKS:
        hook = getattr(pm.hook, hook_name)
        for impl in sorted(hook.get_hookimpls(), key=lambda i: i.plugin_name):
            dist, ver, _ = dists.get(impl.plugin_name, ("?", "?", "?"))
            registry._set_current(impl.plugin_name, dist, ver)
            try:
                impl.function(registry=registry)
            except PluginError:
                raise
            except Exception as exc:
                failures.append(PluginFailure(name=impl.plugin_name, distribution=dist, version=ver,
                                              error=f"{hook_name} failed: {type(exc).__name__}: {exc}"))
    infos = []
    for name, (dist, ver, module) in sorted(dists.items()):
        plugin = pm.get_plugin(name)
        hooks = tuple(sorted(c.name for c in pm.get_hookcallers(plugin) or ())) if plugin is not None else ()
        infos.append(PluginInfo(name=name, distribution=dist, version=ver, module=module, hooks=hooks))
    return PluginSet(manager=pm, registry=registry, plugins=tuple(infos), failures=tuple(failures),
                     disabled=blocked)
