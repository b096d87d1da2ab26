"""What every command shares: the consoles, one error-handling decorator, the options declared
once (--disable-plugin, --hsl-library, -v/-q), loading plugins and this machine's solver
options, logging to stderr, and the progress display (live on a terminal, plain lines otherwise)."""

from __future__ import annotations

import functools
import logging
import os
import signal
import sys
from pathlib import Path

import click
from rich.console import Console

from aerokit.core.config.ipopt_options import LocalOptions
from aerokit.core.contract.errors import AerokitError, Interrupted
from aerokit.core.results.atomic import check_name
from aerokit.core.host.plugins import make_plugin_manager
from aerokit.presentation.safetext import escape

EXIT_INTERRUPTED = 130
EXIT_TERMINATED = 143  # 128 + SIGTERM, as a shell reports a process that SIGTERM ended
#: what a stopped command leaves, unless it says more (aerokit.core.results.atomic: no half-written file)
KEPT = "files finished before it are kept, none is left half-written"

CONTEXT = {"help_option_names": ["-h", "--help"], "max_content_width": 100}


#: the width of a console that is not a terminal (a file, a pipe, a log): so wide that no table
#: wraps or cuts a cell, each row is one line (a terminal keeps its own width)
UNBOUNDED_WIDTH = 100_000


def console(file=None, *, stderr: bool = False, soft_wrap: bool = False) -> Console:
    """A console on ``file`` (default stdout, or stderr when it is looked up at each print): the
    terminal's width on a terminal, else :data:`UNBOUNDED_WIDTH`, so that redirected output is
    never cut to 80 columns."""
    out = Console(file=file, stderr=stderr, soft_wrap=soft_wrap, emoji=False)
    if not out.is_terminal:
        out.width = UNBOUNDED_WIDTH
    return out


def consoles() -> tuple[Console, Console]:
    # stderr is bound now: while the native solvers' messages are collected (sys.stderr redirected,
    # aerokit.core.ocp.native_output), the progress display still reaches the terminal
    return console(), console(sys.stderr, soft_wrap=True)


def fail(err: Console, exc: Exception) -> None:
    code = exc.exit_code if isinstance(exc, AerokitError) else 1
    err.print(f"[bold red]error:[/] {escape(str(exc))}")
    sys.exit(code)


def exit_interrupted(err: Console, exc: BaseException, outcome: str) -> None:
    """Say what stopped the command (Ctrl-C or SIGTERM) and exit with 130 or 143."""
    term = getattr(exc, "signum", signal.SIGINT) == signal.SIGTERM
    what = str(exc)
    err.print(f"[yellow]{'terminated' if term else 'interrupted'}[/]" + (f": {escape(what)}" if what else "")
              + f"; {outcome}")
    sys.exit(EXIT_TERMINATED if term else EXIT_INTERRUPTED)


def reports_errors(*, interrupted: str = KEPT):
    """A command's error handling, in one place: the command is called with the consoles
    ``(out, err)`` first; an AerokitError becomes its message and exit code. Ctrl-C and SIGTERM
    are reported here, saying ``interrupted`` (what is left after the stop), with 130 or 143:
    click would turn a KeyboardInterrupt that left the command into "Aborted!" and exit 1."""
    def decorate(command):
        @functools.wraps(command)
        def wrapper(*args, **kwargs):
            out, err = consoles()
            try:
                return command(out, err, *args, **kwargs)
            except (Interrupted, KeyboardInterrupt) as exc:
                exit_interrupted(err, exc, interrupted)
            except AerokitError as exc:
                fail(err, exc)
            finally:
                stop_logging()
        return wrapper
    return decorate


#: skip plugins: on every command that loads them, one spelling (as messages give it)
disable_plugin_option = click.option(
    "--disable-plugin", "disabled", multiple=True, metavar="NAME",
    help="skip this plugin: NAME, or DIST:NAME for one distribution's (repeatable; or set "
         "AEROKIT_DISABLE_PLUGINS=a,b)")

quiet_option = click.option("-q", "--quiet", is_flag=True, help="no progress, warnings only")
verbose_option = click.option("-v", "--verbose", is_flag=True,
                              help="also aerokit's debug messages and those of the native solvers")
overwrite_results_option = click.option("--overwrite", is_flag=True, help="replace existing result files")

#: the HSL library is this machine's choice: a configuration cannot name a library (docs/security.md)
hsl_option = click.option(
    "--hsl-library", type=click.Path(path_type=Path, dir_okay=False), metavar="LIB.so",
    help="the HSL library IPOPT loads for solver.linear_solver ma27, ma57 or ma86 (default: "
         "$AEROKIT_HSL_LIBRARY, else libhsl.so on the library search path); a configuration cannot set it")


#: how messages name the values set on the command line (as a file name names its keys)
SET_ORIGIN = "--set"


def _parse_sets(_ctx, _param, items: tuple[str, ...]) -> dict:
    """The ``--set KEY=VALUE`` items as {key path: value}, each VALUE read as a TOML value (a bare
    word that is not one is a string); a usage error (exit 2) for an item that is not KEY=VALUE."""
    from aerokit.core.contract import datafiles

    values: dict = {}
    for item in items:
        key, eq, text = item.partition("=")
        key = key.strip()
        parts = key.split(".")
        if not eq or not key:
            raise click.BadParameter(f"{item!r}: give KEY=VALUE, a key path, '=' and a value, e.g. "
                                     "--set devices.rear_wing.angle=6", param_hint="--set")
        if len(parts) < 2 or not all(p.strip() for p in parts):
            raise click.BadParameter(f"{key!r}: a key path names a value inside a section, its parts separated "
                                     "by dots, e.g. grid.step or devices.rear_wing.angle", param_hint="--set")
        if parts[0] == "extends":
            raise click.BadParameter(f"{key}: the files a configuration extends are merged when it is read; "
                                     "give a key path of a value, e.g. grid.step", param_hint="--set")
        try:
            data = datafiles.parse_toml(f"v = {text}")
        except datafiles.Refused:
            data = {}
        values[key] = data["v"] if data.keys() == {"v"} else text
    return values


#: ``--set KEY=VALUE``: a configuration value by its key path, as the Python API's overrides set it
set_option = click.option(
    "--set", "sets", multiple=True, metavar="KEY=VALUE", callback=_parse_sets,
    help="set a configuration value by its key path, e.g. --set devices.rear_wing.angle=6 --set grid.step=20 "
         "(repeatable; VALUE is a TOML value: 6, 6.0, true, \"x\", [1, 2]; a bare word that is not one is a string)")


def with_sets(cfg, values: dict):
    """``cfg`` with the ``--set`` values (ConfigError, exit 2, naming --set and each key that is not valid)."""
    return cfg.with_values(values, origin=SET_ORIGIN) if values else cfg


def sensitivity_units(result, cfg=None) -> dict:
    """The unit of each config value whose lap-time sensitivity ``result`` holds, from ``cfg``, else
    from the configuration the result file records, validated against the installed plugins
    (none where it no longer validates, e.g. its aero map is gone)."""
    if not result.value_sensitivities:
        return {}
    from aerokit.core.config.defaults import value_unit

    if cfg is None:
        from aerokit.core.config.document import Document
        from aerokit.core.config.load import validate

        try:
            cfg = validate(Document.parse(result.config_text, name="<result>"), make_plugin_manager().registry)
        except AerokitError:
            return {}
    return {v.key: value_unit(cfg, v.key) for v in result.value_sensitivities}


def stdout_folder() -> Path:
    """The folder of the file stdout is redirected to (``> r.toml``), found through /proc/self/fd
    where the system has it; else (a pipe, a terminal, no /proc) the current folder."""
    import stat

    try:
        fd = sys.stdout.fileno()
        st = os.fstat(fd)
        if stat.S_ISREG(st.st_mode):
            target = Path(os.readlink(f"/proc/self/fd/{fd}"))
            found = os.stat(target)
            if target.is_absolute() and (found.st_dev, found.st_ino) == (st.st_dev, st.st_ino):
                return target.parent
    except (OSError, ValueError, AttributeError):  # io.UnsupportedOperation is both of the first two
        pass
    return Path.cwd()


def many_solves_options(json_help: str):
    """--set, --json, --disable-plugin, --quiet, --verbose and --hsl-library, in this order: the
    options of the commands that solve several problems (study, convergence, sweep)."""
    options = (set_option, click.option("--json", "as_json", is_flag=True, help=json_help), disable_plugin_option,
               quiet_option, verbose_option, hsl_option)

    def apply(command):
        for option in reversed(options):
            command = option(command)
        return command
    return apply


def load_plugins(disabled: tuple[str, ...], err: Console, quiet: bool = False):
    """The plugin set, with a warning for each plugin that failed to load (unless ``quiet``)."""
    ps = make_plugin_manager(disabled=disabled)
    if not quiet:
        for f in ps.failures:
            warn_failure(err, f, " was not loaded: ")
        for w in ps.warnings:
            err.print(f"[yellow]warning:[/] {escape(w)}")
    return ps


def warn_failure(err: Console, f, what: str = ": ") -> None:
    err.print(f"[yellow]warning:[/] plugin {escape(f.name)} from {escape(f.distribution)} {escape(f.version)}"
              f"{what}{escape(f.error)}")
    if os.environ.get("AEROKIT_DEBUG") and getattr(f, "traceback", ""):
        err.print(escape(f.traceback.rstrip()), highlight=False)


def local_options(hsl_library=None, ipopt_log=None) -> LocalOptions:
    """This machine's solver options: the command line, then the environment (never a configuration)."""
    return LocalOptions.create(hsl_library=hsl_library, ipopt_log=ipopt_log, environ=os.environ)


class _Lines(logging.Formatter):
    """Progress records as they are; any other as "logger: message" ("logger: warning: message")."""

    def format(self, record: logging.LogRecord) -> str:
        text = record.getMessage()
        if record.name == "aerokit.progress":
            return text
        level = f"{record.levelname.lower()}: " if record.levelno >= logging.WARNING else ""
        return f"{record.name}: {level}{text}"


def start_logging(err: Console, *, verbose: bool = False, quiet: bool = False) -> None:
    """Show aerokit's log records on stderr for this command: warnings with -q, progress and
    stages (INFO) by default, and with -v also the debug messages of aerokit and of CasADi and
    IDAS (aerokit.core.ocp.native_output). Undone when the command ends (:func:`reports_errors`)."""
    stop_logging()  # one handler per command, also when the CLI is invoked again in one process
    logger = logging.getLogger("aerokit")
    handler = logging.StreamHandler(err.file)
    handler.aerokit_cli = logger.level  # what to restore
    handler.setFormatter(_Lines())
    logger.addHandler(handler)
    logger.setLevel(logging.WARNING if quiet else logging.DEBUG if verbose else logging.INFO)


def stop_logging() -> None:
    logger = logging.getLogger("aerokit")
    for old in [h for h in logger.handlers if hasattr(h, "aerokit_cli")]:
        logger.removeHandler(old)
        logger.setLevel(old.aerokit_cli)


class SolveProgress:
    """The progress of solves on stderr (a context manager): a live display on a terminal, else
    plain lines through logging (:mod:`aerokit.progress`); nothing when quiet. ``verbose``: IPOPT
    prints its own iterations, so only the stages are shown."""

    def __init__(self, console: Console, quiet: bool, verbose: bool = False):
        self.console = console
        self.quiet = quiet
        self._live = None
        self._plain = None
        if not quiet and (verbose or not console.is_terminal):
            from aerokit.progress import PlainProgress

            self._plain = PlainProgress(iterations=not verbose)

    @property
    def live(self) -> bool:
        """Whether a live display is drawn (else the progress is plain lines, or nothing)."""
        return not self.quiet and self._plain is None

    def __enter__(self):
        if self.live:
            from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

            self._live = Progress(SpinnerColumn(), TextColumn("{task.description}"), TimeElapsedColumn(),
                                  console=self.console, transient=True)
            self._live.__enter__()
            self._task = self._live.add_task("starting")
        return self

    def __exit__(self, *exc):
        if self._live is not None:
            self._live.__exit__(*exc)
        return False

    def stage(self, name: str):
        if self._plain is not None:
            self._plain.stage(name)
        elif self._live is not None:
            self._live.update(self._task, description=f"[bold]{escape(name)}[/]")

    def update(self, p):
        if self._plain is not None:
            self._plain.update(p)
        elif self._live is not None:
            self._live.update(self._task, description=(
                f"[bold]{escape(p.stage)}[/]  iter {p.iteration:4d}  objective {p.objective:10.4f}  "
                f"infeasibility {p.infeasibility:8.2e}  {p.elapsed:6.1f} s"))


def refuse_existing(path: Path, overwrite: bool) -> None:
    """A usage error (exit 2) if ``path`` exists and --overwrite was not given, or cannot be a file name."""
    check_name(path)
    if os.path.lexists(path) and not overwrite:
        raise click.UsageError(f"{path} already exists; choose another name with -o or pass --overwrite")
