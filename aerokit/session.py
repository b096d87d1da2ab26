"""Solving from Python: :func:`load_config` and :func:`solve` (re-exported as ``aerokit.load_config``
and ``aerokit.solve``), and the :class:`Session` they run in (docs/python-api.md).

A session holds what is worth keeping between solves: the plugins, loaded once, and the NLP
functions built for the problems solved so far (a
:class:`~aerokit.core.ocp.structured.FunctionCache`), so that a problem that differs from one
solved before only in bounds (a fixed wing angle, a brake balance, a rate limit) is solved
without building them again. Nothing else carries over: a solve never starts from an earlier
one unless given ``init=``, so the same call gives the same result whatever ran before.

``aerokit.solve`` and ``aerokit.load_config`` use the process's session,
:func:`default_session`, made on first use; a script that wants its own (other plugins
disabled, another cache size, nothing shared) makes a :class:`Session` and calls its methods.
"""

from __future__ import annotations

import logging
import operator
import os
import time
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import Any

from aerokit.core.config.document import Document
from aerokit.core.config.ipopt_options import LocalOptions
from aerokit.core.config.load import RunConfig, validate
from aerokit.core.config.schema import SolverConfig
from aerokit.core.config.structure import shown, structure
from aerokit.core.contract import datafiles
from aerokit.core.contract.errors import ConfigError, SolveFailed
from aerokit.core.host.plugins import PluginSet, make_plugin_manager
from aerokit.core.ocp.structured import FunctionCache
from aerokit.core.results.record import Result
from aerokit.core.studies.run import run
from aerokit.progress import PlainProgress, to_stderr

#: how messages name the keys a call sets (instead of the file that set them before)
OVERRIDE = "override"

_log = logging.getLogger("aerokit.session")


def _key_paths(overrides: Mapping[str, Any] | None, key_paths: Mapping[str, Any], where: str) -> dict[str, Any]:
    """``overrides`` and then ``key_paths`` as one dict of dotted key paths; TypeError for a
    keyword that is not a key path (a misspelt option)."""
    if overrides is not None and not isinstance(overrides, Mapping):
        raise ConfigError(f"{where}(): overrides: must be a dict of key paths and values, e.g. "
                          f"{{\"grid.step\": 20.0}} (got {shown(overrides)})", source=f"aerokit.{where}")
    out = dict(overrides or {})
    for key in key_paths:
        if "." not in key:
            raise TypeError(f"{where}() got an unexpected keyword argument {key!r}; a configuration value is "
                            "set by its key path, e.g. **{\"devices.rear_wing.angle\": 6.0} or "
                            "overrides={\"grid.step\": 20.0}")
    out.update(key_paths)
    for key in out:
        if not isinstance(key, str) or not key or not all(part for part in key.split(".")):
            raise TypeError(f"{where}(): {key!r} is not a key path; give dotted names such as \"vehicle.mass\" "
                            "or \"devices.rear_wing.angle\"")
    return out


def _solve_arguments(max_iter: Any, max_wall_time: Any, init: Any) -> tuple[int | None, Result | None]:
    """ConfigError naming the argument of :meth:`Session.solve` that is unusable (``max_iter`` and
    ``max_wall_time`` are checked as ``[solver]`` checks them); else ``max_iter`` (a numpy
    integer as an int) and the result ``init`` is or names."""
    if not isinstance(max_iter, (bool, int)) and hasattr(max_iter, "__index__"):
        max_iter = operator.index(max_iter)
    problems: list[str] = []
    given = {k: v for k, v in (("max_iter", max_iter), ("max_wall_time", max_wall_time)) if v is not None}
    structure(SolverConfig, given, path="", problems=problems)
    if init is not None and not isinstance(init, Result):
        if not isinstance(init, (str, os.PathLike)):
            problems.append(f"init: must be a Result or the path of a result file (got {shown(init)})")
        elif (why := datafiles.refusal(init)) is not None:
            problems.append(f"init: {os.fspath(init)} {why}; give a Result or the path of a result file that "
                            "aerokit run wrote")
    if problems:
        raise ConfigError([f"solve(): {p}" for p in problems], source="aerokit.solve")
    if isinstance(init, (str, os.PathLike)):
        from aerokit.core.results.hdf5 import read_result

        init = read_result(init)
    return max_iter, init


def _document(config: str | os.PathLike | Mapping) -> Document:
    """The document of a path, a TOML text or a dict (see :meth:`Session.load_config`)."""
    if isinstance(config, Mapping):
        return Document.parse(config, name="<dict>")
    if isinstance(config, os.PathLike):
        return Document.read(config)
    if not isinstance(config, str):
        raise TypeError(f"a configuration is a path, a TOML string, a dict or a RunConfig (got {type(config).__name__})")
    if not _is_file(config) and ("\n" in config or "=" in config):
        return Document.parse(config, name="<string>")
    return Document.read(config)


def _is_file(text: str) -> bool:
    try:
        return Path(text).is_file()
    except (OSError, ValueError):  # e.g. longer than a file name can be
        return False


class Session:
    """Plugins loaded once and the NLP functions built by earlier solves (see the module).

    ``disabled``: plugins not to load (as ``--disable-plugin``); ``cache_size``: how many problem
    structures keep their functions (each some tens of MB on a real circuit); ``hsl_library``:
    the HSL library for ``solver.linear_solver`` ma27/ma57/ma86 (default: $AEROKIT_HSL_LIBRARY).
    """

    def __init__(self, *, disabled: Iterable[str] = (), cache_size: int = 2, hsl_library: str | os.PathLike | None = None):
        self.disabled = tuple(disabled)
        self.cache = FunctionCache(capacity=cache_size)
        self._hsl_library = hsl_library
        self._plugins: PluginSet | None = None
        self._local: LocalOptions | None = None
        self.solves = 0

    @property
    def plugins(self) -> PluginSet:
        """The plugin set, loaded on first use (a plugin that failed to load is in ``.failures``)."""
        if self._plugins is None:
            self._plugins = make_plugin_manager(disabled=self.disabled)
            for f in self._plugins.failures:
                _log.warning("plugin %s from %s %s was not loaded: %s", f.name, f.distribution, f.version, f.error)
        return self._plugins

    def _local_options(self) -> LocalOptions:
        if self._local is None:
            self._local = LocalOptions.create(hsl_library=self._hsl_library, environ=os.environ)
        return self._local

    def reset(self) -> None:
        """Forget the built functions and the plugins (load them again, e.g. after installing one)."""
        self.cache = FunctionCache(capacity=self.cache.capacity)
        self._plugins = None
        self._local = None

    def load_config(self, config: str | os.PathLike | Mapping | RunConfig, overrides: Mapping[str, Any] | None = None,
                    **key_paths: Any) -> RunConfig:
        """A validated configuration from a path, a TOML string, a dict or a RunConfig, with the
        values of ``overrides`` and ``key_paths`` set (dotted key paths, ``devices.NAME.key`` by
        device name).

        A ``str`` is TOML text if it holds a newline or an ``=`` (``'extends = "q.toml"'``) and
        no file of that name exists, else a path; a ``pathlib.Path`` is always a path. In a TOML string or a dict,
        ``extends`` and other paths are relative to the current folder. Raises ConfigError, which
        lists every problem, each naming the file or ``<string>``/``<dict>`` and the key (``override``
        for a key set here).
        """
        values = _key_paths(overrides, key_paths, "load_config")
        if isinstance(config, RunConfig):
            cfg = config
        else:
            cfg = validate(_document(config), self.plugins.registry)
        return cfg.with_values(values, origin=OVERRIDE) if values else cfg

    def solve(self, config: str | os.PathLike | Mapping | RunConfig, overrides: Mapping[str, Any] | None = None, *,
              init: Result | str | os.PathLike | None = None, sensitivities: Iterable[str] = (),
              max_iter: int | None = None,
              max_wall_time: float | None = None, progress: bool | Callable | None = None, verbose: bool = False,
              raise_on_failure: bool = True, **key_paths: Any) -> Result:
        """Solve the minimum-lap-time problem of ``config`` (anything :meth:`load_config` takes,
        with the same ``overrides`` and key paths) and return its :class:`~aerokit.core.results.record.Result`.

        ``init``: a result of the same (or a similar) problem to start from, primal and dual,
        or the path of its file (as ``aerokit run --init``). ``sensitivities``: config key paths
        whose d(lap time)/d(value) is also computed (as ``--sensitivity``). ``max_iter``: IPOPT iterations per stage;
        ``max_wall_time``: seconds for the whole solve. ``progress``: True prints a line on stderr
        at each stage, every few iterations and at the end; a callable is called after every
        IPOPT iteration with an :class:`aerokit.core.solve.ipopt.Progress`. ``verbose``: IPOPT prints its own
        output. ``raise_on_failure``: if IPOPT does not converge or the solution is not
        physically valid, raise :class:`aerokit.SolveFailed` (its ``.result`` holds the result);
        False returns the result, whose ``.success`` is then False.

        Otherwise every stage is logged at INFO to ``aerokit.progress``, the outcome to
        ``aerokit.session`` (shown after ``logging.basicConfig(level=logging.INFO)``).
        """
        max_iter, init = _solve_arguments(max_iter, max_wall_time, init)
        cfg = self.load_config(config, _key_paths(overrides, key_paths, "solve"))
        if sensitivities:
            cfg = cfg.with_sensitivities(list(sensitivities))
        emit = to_stderr() if progress is True else _log.info
        plain = PlainProgress(emit=emit if progress is True else None, iterations=progress is True and not verbose)
        t0 = time.perf_counter()
        hits = self.cache.hits
        try:
            result = run(cfg, self.plugins, command=f"aerokit.solve({cfg.source!r})", verbose=verbose,
                         progress=progress if callable(progress) else plain.update, on_stage=plain.stage,
                         max_iter=max_iter, max_wall_time=max_wall_time, init=init, cache=self.cache,
                         local=self._local_options())
            failed = None
        except SolveFailed as exc:
            if exc.result is None:
                raise
            result, failed = exc.result, exc
        self.solves += 1
        outcome = (f"{result.track.name}: lap {result.laptime:.3f} s, "
                   f"{'success' if result.success else 'NOT a success'}; {result.solver.iterations} iterations; "
                   f"build {result.solver.build_time:.2f} s (functions "
                   f"{'reused' if self.cache.hits > hits else 'built'}), {time.perf_counter() - t0:.1f} s in all")
        emit(outcome)
        if failed is not None and raise_on_failure:
            raise failed
        return result

    def __repr__(self) -> str:
        plugins = "not loaded yet" if self._plugins is None else f"{len(self._plugins.plugins)} loaded"
        return (f"<aerokit.Session: {self.solves} solves; plugins {plugins}; function cache: "
                f"{self.cache.hits} reused, {self.cache.misses} built, keeps {self.cache.capacity} structures>")


_default: Session | None = None


def default_session() -> Session:
    """The session of this process that ``aerokit.solve`` and ``aerokit.load_config`` use: made on
    first use, kept until the process ends (``.reset()`` forgets its functions and plugins)."""
    global _default
    if _default is None:
        _default = Session()
    return _default


def load_config(config: str | os.PathLike | Mapping | RunConfig, overrides: Mapping[str, Any] | None = None,
                **key_paths: Any) -> RunConfig:
    """:meth:`Session.load_config` in the process's :func:`default_session`."""
    return default_session().load_config(config, overrides, **key_paths)


def solve(config: str | os.PathLike | Mapping | RunConfig, overrides: Mapping[str, Any] | None = None,
          **options: Any) -> Result:
    """:meth:`Session.solve` in the process's :func:`default_session`: functions built for a
    problem are reused by the next solve of the same structure (e.g. another fixed wing angle).

    >>> import aerokit
    >>> r = aerokit.solve("configs/quickstart.toml", **{"devices.rear_wing.angle": 6.0})
    >>> r = aerokit.solve("configs/quickstart.toml", overrides={"devices.rear_wing.angle": 6.0})
    """
    return default_session().solve(config, overrides, **options)
