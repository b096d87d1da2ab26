"""The ``aerokit`` command line. Thin: every command parses, calls into ``aerokit.core``, and reports
through :mod:`aerokit.presentation.console` and :mod:`aerokit.presentation.listings`; one decorator
(:func:`.common.reports_errors`) turns errors into messages and exit codes.

Exit codes: 0 success; 1 user error; 2 invalid configuration, plugin or input (also click's
usage errors, and an output that cannot be written, checked before any solve); 3 the solver did
not converge (the unconverged result is still written, marked success = false); 130 interrupted
(Ctrl-C), 143 terminated (SIGTERM): the solve stops, nothing half-written is left.
"""

from __future__ import annotations

import os
import signal
import sys

import click
from aerokit.core.contract.errors import Interrupted, PluginError
from aerokit.core.host.plugins import add_commands, make_plugin_manager
from aerokit.presentation.safetext import escape

from .aero import aero
from .common import CONTEXT, console, exit_interrupted, warn_failure
from .laws import law
from .plugins import plugins, tracks
from .results import compare, export, plot, report, show
from .solve import check, run
from .studies import convergence, study, sweep


def version_text() -> str:
    """aerokit's version and those of the solvers it runs on (``aerokit --version``)."""
    import platform

    import casadi

    from aerokit.core.contract.api import __version__
    from aerokit.core.solve.native_libs import ipopt_version

    return (f"aerokit {__version__} (CasADi {casadi.__version__}, IPOPT {ipopt_version() or 'version unknown'}, "
            f"Python {platform.python_version()})")


def _show_version(ctx, _param, value):
    if value and not ctx.resilient_parsing:
        click.echo(version_text())
        ctx.exit()


@click.group(context_settings=CONTEXT)
@click.option("--version", is_flag=True, expose_value=False, is_eager=True, callback=_show_version,
              help="Show the versions of aerokit, CasADi and IPOPT and exit.")
def cli():
    """aerokit: minimum lap time of a car with active aerodynamics.

    \b
    Examples:
      aerokit run configs/quickstart.toml            solve the quick-start circuit
      aerokit run configs/paper/c1.toml -o c1.h5     the study's static-wing car on Catalunya
      aerokit show c1.h5                             summary of a result file
      aerokit plot c4.h5 --baseline c1.h5            figures (Figs. 7-12 of the study)
      aerokit report c4.h5 --baseline c1.h5 -o r.html  one self-contained HTML report
      aerokit export c1.h5 --format parquet          the result as a table (CSV or Parquet)
      aerokit plugins                                installed devices, tyres, powertrains, tracks
      aerokit tracks                                 tracks found on the search path

    Tracks are found by name in $AEROKIT_TRACK_PATH, then in the user data folder, then among
    aerokit's generated circuits; a path to a CSV file works too.
    """


for _command in (run, show, convergence, study, sweep, compare, plot, report, export, plugins, tracks, check, aero, law):
    cli.add_command(_command)


def _sigterm(signum, _frame):
    raise Interrupted("SIGTERM received", signum)


def main():
    if signal.getsignal(signal.SIGTERM) is not signal.SIG_IGN:  # SIGTERM unwinds like Ctrl-C
        signal.signal(signal.SIGTERM, _sigterm)
    try:
        _main()
    except (Interrupted, KeyboardInterrupt) as exc:  # outside `aerokit run` (which says what it kept)
        exit_interrupted(console(stderr=True, soft_wrap=True), exc,
                         "files finished before it are kept, none is left half-written")


def _asked_command(args: list[str]) -> str | None:
    """The command named on the command line (its first argument that is not an option)."""
    return next((a for a in args if not a.startswith("-")), None)


def _main():
    err = console(stderr=True, soft_wrap=True)
    try:
        try:
            ps = make_plugin_manager()
        except PluginError as exc:
            # e.g. two distributions declare one name: every command that loads plugins says so, and a
            # command that plugins would have added says why it is missing
            asked = _asked_command(sys.argv[1:])
            if asked is not None and asked not in cli.commands:
                err.print(f"[yellow]warning:[/] no plugin commands were added: {escape(str(exc))}")
        else:
            for f in add_commands(ps, cli):
                warn_failure(err, f)
        cli(standalone_mode=True)
    except Exception as exc:  # an aerokit bug: say so plainly, keep the traceback for AEROKIT_DEBUG=1
        if os.environ.get("AEROKIT_DEBUG"):
            raise
        err.print(f"[bold red]internal error[/] ({type(exc).__name__}): {escape(str(exc))}\n"
                  "This is a bug in aerokit or a plugin, not in your input. Rerun with AEROKIT_DEBUG=1 for the "
                  "traceback and please report it.")
        sys.exit(1)
