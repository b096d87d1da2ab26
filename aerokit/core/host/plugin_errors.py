"""Who broke what, and where: the file and line at which plugin code raised, and the one
PluginError that names the plugin, its distribution and version, the component and every problem.

The host uses both when a plugin fails to load or register (:mod:`.plugins`), when a track
source fails (:mod:`.tracks`) and when a run's component breaks the contract or cannot be built
(:mod:`.component_checks`, the problem build); :mod:`aerokit.testing` reports a constructor's
exception the way the host does.
"""

from __future__ import annotations

import importlib.util
import sys
import traceback
from pathlib import Path
from typing import Any

from ..contract.errors import PluginError

_AEROKIT = Path(__file__).resolve().parents[2]  # the aerokit package folder


# --- where an exception was raised --------------------------------------------------------------

def raised_at(exc: BaseException, near: object | None = None) -> str:
    """``file:line`` of the frame that raised ``exc`` in the code of ``near`` (a class, a module or
    a module's file: its package folder), else the deepest frame outside aerokit and the
    libraries, else the deepest."""
    if isinstance(exc, SyntaxError) and exc.filename:
        return f"{exc.filename}:{exc.lineno}"
    frames = traceback.extract_tb(exc.__traceback__)
    if not frames:
        return "?"
    folder = _package_folder(near)
    pick = None
    if folder is not None:
        pick = next((f for f in reversed(frames) if _under(f.filename, folder)), None)
    if pick is None:
        pick = next((f for f in reversed(frames) if not _under(f.filename, _AEROKIT)
                     and not f.filename.startswith("<") and "site-packages" not in f.filename
                     and "/lib/python" not in f.filename), None)
    pick = pick or frames[-1]
    return f"{pick.filename}:{pick.lineno}"


def module_file(name: str) -> Path | None:
    """Where module ``name`` would be imported from, without importing it (None if unknown)."""
    try:
        spec = importlib.util.find_spec(name)
    except (ImportError, ValueError):
        return None
    return Path(spec.origin) if spec is not None and spec.origin and spec.has_location else None


def _package_folder(obj: object | None) -> Path | None:
    if obj is None:
        return None
    if isinstance(obj, (str, Path)):
        path = obj
    else:
        module = obj if hasattr(obj, "__file__") else sys.modules.get(getattr(obj, "__module__", ""), None)
        path = getattr(module, "__file__", None)
    if not path:
        return None
    path = Path(path).resolve()
    # a package's own folder; a single-module plugin's file
    return path.parent if path.name == "__init__.py" or path.parent.joinpath("__init__.py").is_file() else path


def _under(filename: str, folder: Path) -> bool:
    try:
        return Path(filename).resolve().is_relative_to(folder)
    except (OSError, ValueError):
        return False


def formatted_traceback(exc: BaseException) -> str:
    """The whole traceback of ``exc``, as Python prints it (kept with a plugin's load error)."""
    return "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))


# --- one PluginError naming who -------------------------------------------------------------------

def identify(entry: Any) -> str:
    """``plugin 'x' (distribution d 1.0)`` for a registry entry (or anything with those attributes)."""
    return (f"plugin {getattr(entry, 'plugin', '?')!r} (distribution {getattr(entry, 'distribution', '?')} "
            f"{getattr(entry, 'version', '?')})")


def plugin_error(entry: Any, component: str, problems: list[str]) -> PluginError:
    """One error for a component that broke the contract: who, then every problem."""
    head = f"{identify(entry)}: {component} does not keep the aerokit plugin contract (docs/plugins.md):"
    return PluginError(head + "\n" + "\n".join(f"  - {p}" for p in problems))


def component_error(registry: Any, comp: Any, problems: list[str], source: str = "") -> PluginError:
    """:func:`plugin_error` for a run's component (its ComponentConfig), naming the plugin that
    registered it and where the run asked for it (``comp.source``, else ``source``)."""
    entry = registry.entry(comp.kind, comp.plugin)
    where = comp.source or source
    if comp.kind == "device":
        label = f"device {comp.plugin!r} (the device {comp.name!r} of {where})"
    else:
        label = f"{comp.kind} {comp.plugin!r} (the [{comp.kind}] of {where})"
    return plugin_error(entry, label, problems)


def construction_problem(exc: Exception, cls: type) -> str:
    """The problem of a constructor that raised something other than a configuration problem."""
    return (f"__init__(name, config, context): raised {type(exc).__name__}: {exc} (at {raised_at(exc, cls)}); "
            "expected a component built from its validated Config (raise ValueError for a configuration it cannot "
            "accept)")


def construction_error(registry: Any, comp: Any, exc: Exception, source: str = "") -> PluginError:
    """A component whose constructor raised something other than a configuration problem."""
    return component_error(registry, comp, [construction_problem(exc, comp.cls)], source)
