"""Plugin discovery: entry points in the group ``aerokit``, loaded into a fresh pluggy manager.

Built-in and third-party plugins take exactly the same path. A plugin that fails to import or
to register is recorded (with its distribution and the error) and skipped; the rest load.
There is no module-level manager: every call builds a new one.

Two distributions never silently share a name: an entry-point name (or a component name)
declared by two distributions is an error naming both, until the user picks one, by disabling
the other as ``DIST:NAME`` (``--disable-plugin`` / ``AEROKIT_DISABLE_PLUGINS``) or by
preferring distributions in order (``AEROKIT_PLUGIN_PREFER=aerokit``). Built-ins have no
precedence of their own, so an installed package cannot displace one unnoticed.

The built-ins are the entry points of the distribution that is this aerokit (:func:`discover`):
another distribution named ``aerokit`` on the path is reported by name and location, and none of
its code is imported. Plugin code that raises, or calls ``sys.exit``, while it is imported or
registers is a load failure naming the plugin and its distribution; Ctrl-C still interrupts.
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterable
from importlib.metadata import Distribution, EntryPoint, distributions
from pathlib import Path

import attrs
import pluggy

from ..contract.api import PLUGIN_API_VERSION, PLUGIN_API_VERSIONS, __version__
from ..contract.distribution import PACKAGE as _PACKAGE, is_this_aerokit
from . import hookspecs
from ..contract.errors import Interrupted, PluginError
from .registry import DISABLE_ENV, PREFER_ENV, Registry, pick, resolve_hint
from .plugin_errors import formatted_traceback, module_file, raised_at

ENTRY_POINT_GROUP = "aerokit"
REGISTRATION_HOOKS = ("aerokit_register_devices", "aerokit_register_tyres", "aerokit_register_powertrains",
                      "aerokit_register_tracks", "aerokit_register_laws")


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
    error: str  # what failed, with the file and line that raised
    traceback: str = ""  # the whole traceback, shown with AEROKIT_DEBUG=1


@attrs.frozen(kw_only=True, eq=False)
class PluginSet:
    """A loaded plugin manager, its registry, and what loaded or failed."""

    manager: pluggy.PluginManager
    registry: Registry
    plugins: tuple[PluginInfo, ...]
    failures: tuple[PluginFailure, ...]
    disabled: tuple[str, ...]  # as asked for, then DIST:NAME of entry points another distribution won
    warnings: tuple[str, ...] = ()  # e.g. a disabled name no installed plugin has


#: (name, version) of each distribution by its location: reading a distribution's metadata parses
#: its METADATA file, and every entry point and every plugin manager asks again
_DISTRIBUTIONS: dict[str, tuple[str, str]] = {}


def _dist_of(ep: EntryPoint) -> tuple[str, str]:
    dist = getattr(ep, "dist", None)
    if dist is None:
        return "?", "?"
    where = _location(dist)
    if where not in _DISTRIBUTIONS:
        _DISTRIBUTIONS[where] = (dist.metadata["Name"], dist.version)
    return _DISTRIBUTIONS[where]


def _failed(exc: BaseException) -> str:
    """What plugin code did instead of loading: the exception, or the exit it asked for."""
    if isinstance(exc, SystemExit):
        return f"called sys.exit({exc.code!r}), which a plugin may not do"
    return f"{type(exc).__name__}: {exc}"


def _normal(name: object) -> str:
    return re.sub(r"[-_.]+", "-", name).lower() if isinstance(name, str) else ""


def _name(dist: Distribution) -> str:
    """The distribution's name, from its metadata folder's name where that says it
    (``name-version.dist-info``, as importlib.metadata itself reads it): parsing every installed
    distribution's METADATA file took most of the plugin discovery's time."""
    folder = getattr(dist, "_path", None)
    if isinstance(folder, Path) and folder.suffix in (".dist-info", ".egg-info"):
        stem = folder.name[: -len(folder.suffix)].partition("-")[0]
        if stem:
            return stem
    return dist.metadata["Name"]


def _location(dist: Distribution) -> str:
    return str(getattr(dist, "_path", None) or dist.locate_file(""))


def discover(group: str = ENTRY_POINT_GROUP, package: Path = _PACKAGE) -> tuple[list[EntryPoint], list[str]]:
    """The entry points of ``group`` and what was left out, as warnings.

    One distribution per name, the first on the path (as :func:`importlib.metadata.entry_points`),
    except ``aerokit``: its entry points are those of the distribution(s) that installed the
    imported package (:func:`is_this_aerokit`), and each must be a module of that package. Any
    other distribution named aerokit is a conflict, reported by name and location; its entry
    points are never loaded."""
    seen: set[str] = set()
    eps: list[EntryPoint] = []
    own: set[str] = set()
    notes: list[str] = []
    for dist in distributions():
        name = _normal(_name(dist))
        if not name or (name in seen and name != "aerokit"):
            continue
        seen.add(name)
        try:
            found = list(dist.entry_points.select(group=group))
        except Exception as exc:  # unreadable metadata: skipped, said
            notes.append(f"the entry points of {dist.metadata['Name']} ({_location(dist)}) cannot be read: {exc}")
            continue
        if name != "aerokit":
            eps += found
            continue
        if not is_this_aerokit(dist, package):
            notes.append(f"another distribution named aerokit ({dist.version}, at {_location(dist)}) is on the path; "
                         f"it is not this aerokit (the package at {package}), so its entry points "
                         f"({', '.join(sorted(e.name for e in found)) or 'none'}) are not loaded and none of its code "
                         "is imported: remove it, or take its folder off the Python path")
            continue
        for ep in found:
            if ep.name in own:
                continue  # a second record of this aerokit (e.g. an egg-info beside an editable install)
            if ep.module.split(".")[0] != "aerokit":
                notes.append(f"aerokit's entry point {ep.name} = {ep.value} ({_location(dist)}) is not a module of "
                             "aerokit, so it is not loaded: reinstall aerokit")
                continue
            own.add(ep.name)
            eps.append(ep)
    return eps, notes


def _env_list(var: str) -> tuple[str, ...]:
    return tuple(x.strip() for x in os.environ.get(var, "").split(",") if x.strip())


def disabled_from_env() -> tuple[str, ...]:
    return _env_list(DISABLE_ENV)


def preferred_from_env() -> tuple[str, ...]:
    return _env_list(PREFER_ENV)


def _how_disabled(disabled: Iterable[str], env: tuple[str, ...]) -> dict[str, str]:
    """How each disabled name was disabled, for messages."""
    how = {n: f"{DISABLE_ENV}={','.join(env)}" for n in env}
    how.update({n: f"--disable-plugin {n}" for n in disabled})
    return how


def api_mismatch(api: object) -> str:
    """Why a plugin that declares ``AEROKIT_PLUGIN_API = api`` is not loaded, and what to do."""
    provided = ", ".join(map(str, PLUGIN_API_VERSIONS[:-1])) + f" and {PLUGIN_API_VERSIONS[-1]}"
    if isinstance(api, int) and not isinstance(api, bool) and api > PLUGIN_API_VERSION:
        return (f"needs aerokit's plugin API {api}; this aerokit ({__version__}) provides API {provided}: "
                "upgrade aerokit")
    return (f"declares AEROKIT_PLUGIN_API = {api!r}; this aerokit ({__version__}) provides API {provided} "
            "(an integer): upgrade the plugin, or correct the declaration")


def make_plugin_manager(*, disabled: Iterable[str] = (), extra: Iterable[tuple[str, object]] = (),
                        use_entry_points: bool = True, prefer: Iterable[str] = ()) -> PluginSet:
    """Build a plugin manager and registry.

    :param disabled: plugins to skip, in addition to ``AEROKIT_DISABLE_PLUGINS``: entry-point
        names, or ``DIST:NAME`` for the entry point of one distribution.
    :param extra: (name, object) plugins registered directly (tests, notebooks).
    :param use_entry_points: load the ``aerokit`` entry-point group.
    :param prefer: distributions that win a name two distributions declare, in order, before
        those of ``AEROKIT_PLUGIN_PREFER``. A clash no preference settles is a PluginError.
    """

    disabled, extra = tuple(disabled), tuple(extra)
    env = disabled_from_env()
    blocked = tuple(dict.fromkeys([*env, *disabled]))
    how = _how_disabled(disabled, env)
    preferred = tuple(dict.fromkeys([*prefer, *preferred_from_env()]))
    pm = pluggy.PluginManager("aerokit")
    pm.add_hookspecs(hookspecs)
    for name in blocked:
        if ":" not in name:
            pm.set_blocked(name)
    dists: dict[str, tuple[str, str, str]] = {}
    failures: list[PluginFailure] = []
    found, notes = discover() if use_entry_points else ([], [])
    eps = sorted(found, key=lambda e: (_dist_of(e)[0], e.name))
    plain = {e.name for e in eps} | {n for n, _ in extra}
    qualified = {f"{_dist_of(e)[0]}:{e.name}" for e in eps}
    warnings = notes + [f"{name!r} is disabled ({how[name]}) but no installed plugin is called that; installed: "
                f"{', '.join(sorted(qualified if ':' in name else plain)) or '(none)'}"
                for name in blocked if name not in plain | qualified]
    eps = [e for e in eps if e.name not in blocked and f"{_dist_of(e)[0]}:{e.name}" not in blocked]
    lost: list[str] = []
    for name in dict.fromkeys(e.name for e in eps):
        clash = [e for e in eps if e.name == name]
        if len(clash) < 2:
            continue
        found = [_dist_of(e) for e in clash]
        win = pick(found, preferred)
        if win is None:
            raise PluginError(f"two distributions declare the aerokit plugin (entry point) {name!r}: "
                              + " and ".join(f"{d} {v} ({e.value})" for (d, v), e in zip(found, clash))
                              + "; neither is loaded until you "
                              + resolve_hint((found[0][0], name), (found[1][0], name)))
        for i, (d, _) in enumerate(found):
            if i != win:
                lost.append(f"{d}:{name}")
                how[f"{d}:{name}"] = f"{PREFER_ENV}={','.join(preferred)} chose {found[win][0]}'s"
        eps = [e for e in eps if e.name != name or e is clash[win]]
    for ep in eps:
        dist, ver = _dist_of(ep)
        if pm.is_blocked(ep.name):
            continue
        try:
            obj = ep.load()
            api = getattr(obj, "AEROKIT_PLUGIN_API", PLUGIN_API_VERSION)
        except (KeyboardInterrupt, Interrupted):
            raise
        except BaseException as exc:  # a broken plugin must not take aerokit down, nor end it (sys.exit)
            at = raised_at(exc, module_file(ep.module))
            failures.append(PluginFailure(name=ep.name, distribution=dist, version=ver,
                                          error=f"failed to import {ep.value}: {_failed(exc)} (at {at})",
                                          traceback=formatted_traceback(exc)))
            continue
        if api not in PLUGIN_API_VERSIONS:
            failures.append(PluginFailure(name=ep.name, distribution=dist, version=ver,
                                          error=api_mismatch(api)))
            continue
        try:
            pm.register(obj, name=ep.name)
        except (KeyboardInterrupt, Interrupted):
            raise
        except BaseException as exc:
            failures.append(PluginFailure(name=ep.name, distribution=dist, version=ver,
                                          error=f"could not be registered: {_failed(exc) if isinstance(exc, SystemExit) else exc}"))
            continue
        dists[ep.name] = (dist, ver, ep.value)
    for name, obj in extra:
        pm.register(obj, name=name)
        dists[name] = ("(in-process)", "-", getattr(obj, "__name__", repr(obj)))
    try:
        pm.check_pending()
    except pluggy.PluginValidationError as exc:
        raise PluginError(f"a plugin implements a hook aerokit does not define: {exc}") from None

    registry = Registry(disabled={n: how[n] for n in blocked + tuple(lost)}, prefer=preferred)
    # one plugin at a time, all its registration hooks or none: a hook that raises leaves nothing
    # of its plugin registered (nor its commands), so what is listed as not loaded is not usable
    impls: dict[str, list] = {}
    for hook_name in REGISTRATION_HOOKS:
        for impl in getattr(pm.hook, hook_name).get_hookimpls():
            impls.setdefault(impl.plugin_name, []).append((hook_name, impl))
    for plugin_name in sorted(impls):
        dist, ver, _ = dists.get(plugin_name, ("?", "?", "?"))
        registry._set_current(plugin_name, dist, ver)
        saved = registry._snapshot()
        for hook_name, impl in impls[plugin_name]:
            try:
                impl.function(registry=registry)
            except (PluginError, KeyboardInterrupt, Interrupted):
                raise
            except BaseException as exc:  # also sys.exit: the plugin is not loaded, aerokit goes on
                registry._restore(saved)
                pm.unregister(name=plugin_name)
                dists.pop(plugin_name, None)
                failures.append(PluginFailure(
                    name=plugin_name, distribution=dist, version=ver,
                    error=f"{hook_name} failed: {_failed(exc)} (at {raised_at(exc, impl.plugin)}); "
                          "nothing the plugin registered is kept", traceback=formatted_traceback(exc)))
                break
    registry.note_failed([f"{f.name} from {f.distribution} {f.version}" for f in failures])
    infos = []
    for name, (dist, ver, module) in sorted(dists.items()):
        plugin = pm.get_plugin(name)
        hooks = tuple(sorted(c.name for c in pm.get_hookcallers(plugin) or ())) if plugin is not None else ()
        infos.append(PluginInfo(name=name, distribution=dist, version=ver, module=module, hooks=hooks))
    return PluginSet(manager=pm, registry=registry, plugins=tuple(infos), failures=tuple(failures),
                     disabled=blocked + tuple(f"{n} ({how[n]})" for n in lost) + registry.lost,
                     warnings=tuple(warnings))


def add_commands(plugin_set: PluginSet, cli) -> list[PluginFailure]:
    """Let each plugin add its commands to ``cli`` (``aerokit_add_commands``), one plugin at a time.

    A plugin whose hook raises, or that replaces a command already there, is rolled back (its
    commands are not added) and returned as a failure; the others keep theirs.
    """
    infos = {p.name: p for p in plugin_set.plugins}
    failures = []
    for impl in plugin_set.manager.hook.aerokit_add_commands.get_hookimpls():
        before = dict(cli.commands)
        try:
            impl.function(cli=cli)
            replaced = sorted(n for n, c in before.items() if cli.commands.get(n) is not c)
            error = (f"aerokit_add_commands replaced the command{'s' if len(replaced) > 1 else ''} "
                     f"{', '.join(replaced)}; a plugin may only add commands of new names") if replaced else None
        except (KeyboardInterrupt, Interrupted):
            raise
        except BaseException as exc:  # a broken plugin must not break the command line, nor end it
            error = f"aerokit_add_commands failed: {_failed(exc)} (at {raised_at(exc, impl.plugin)})"
        if error is not None:
            cli.commands.clear()
            cli.commands.update(before)
            info = infos.get(impl.plugin_name)
            failures.append(PluginFailure(name=impl.plugin_name, distribution=info.distribution if info else "?",
                                          version=info.version if info else "?",
                                          error=error + "; its commands are not available"))
    return failures
