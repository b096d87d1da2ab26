"""The ``aerokit`` command line. Thin: every command parses, calls into ``aerokit.core``, and reports.

Exit codes: 0 success; 1 user error; 2 invalid configuration, plugin or input (also click's
usage errors, and an output that cannot be written, checked before any solve); 3 the solver did
not converge (the unconverged result is still written, marked success = false); 130 interrupted
(Ctrl-C), 143 terminated (SIGTERM): the solve stops, nothing half-written is left.
"""

from __future__ import annotations

import json
import shlex
import signal
import sys
from pathlib import Path

import click
from rich.console import Console

from aerokit.safetext import escape

EXIT_INTERRUPTED = 130
EXIT_TERMINATED = 143  # 128 + SIGTERM, as a shell reports a process that SIGTERM ended

_CONTEXT = {"help_option_names": ["-h", "--help"], "max_content_width": 100}


def _consoles():
    # stderr is bound now: while the native solvers' messages are collected (sys.stderr redirected,
    # aerokit.core.ocp.native_output), the progress display still reaches the terminal
    return Console(), Console(file=sys.stderr, soft_wrap=True)


def _fail(err: Console, exc: Exception) -> None:
    from aerokit.core.contract.errors import AerokitError

    code = exc.exit_code if isinstance(exc, AerokitError) else 1
    err.print(f"[bold red]error:[/] {escape(str(exc))}")
    sys.exit(code)


def _exit_interrupted(err: Console, exc: BaseException, outcome: str) -> None:
    """Say what stopped the command (Ctrl-C or SIGTERM) and exit with 130 or 143."""
    term = getattr(exc, "signum", signal.SIGINT) == signal.SIGTERM
    what = str(exc)
    err.print(f"[yellow]{'terminated' if term else 'interrupted'}[/]" + (f": {escape(what)}" if what else "")
              + f"; {outcome}")
    sys.exit(EXIT_TERMINATED if term else EXIT_INTERRUPTED)


def _with_repair(cfg, repair: bool):
    """``cfg`` with track.repair set when --repair was given."""
    return cfg.with_value("track.repair", True) if repair else cfg


def _plugins(disabled: tuple[str, ...], err: Console, quiet: bool = False):
    from aerokit.core.host.plugins import make_plugin_manager

    ps = make_plugin_manager(disabled=disabled)
    if not quiet:
        for f in ps.failures:
            _warn_failure(err, f, " was not loaded: ")
        for w in ps.warnings:
            err.print(f"[yellow]warning:[/] {escape(w)}")
    return ps


def _warn_failure(err: Console, f, what: str = ": ") -> None:
    err.print(f"[yellow]warning:[/] plugin {escape(f.name)} from {escape(f.distribution)} {escape(f.version)}"
              f"{what}{escape(f.error)}")
#: the HSL library is this machine's choice: a configuration cannot name a library (docs/security.md)
_hsl_option = click.option(
    "--hsl-library", type=click.Path(path_type=Path, dir_okay=False), metavar="LIB.so",
    help="the HSL library IPOPT loads for solver.linear_solver ma27, ma57 or ma86 (default: "
         "$AEROKIT_HSL_LIBRARY, else libhsl.so on the library search path); a configuration cannot set it")


def _local_options(hsl_library=None, ipopt_log=None):
    """This machine's solver options: the command line, then the environment (never a configuration)."""
    import os

    from aerokit.core.config.ipopt_options import LocalOptions

    return LocalOptions.create(hsl_library=hsl_library, ipopt_log=ipopt_log, environ=os.environ)


def _show_native_messages(err: Console) -> None:
    """-v: show the messages of CasADi and IDAS that aerokit logs (aerokit.core.ocp.native_output)."""
    import logging

    logger = logging.getLogger("aerokit")
    for old in [h for h in logger.handlers if getattr(h, "aerokit_cli", False)]:
        logger.removeHandler(old)  # one per command, also when the CLI is invoked again in one process
    handler = logging.StreamHandler(err.file)
    handler.aerokit_cli = True
    handler.setFormatter(logging.Formatter("%(name)s: %(message)s"))
    logger.addHandler(handler)
    logger.setLevel(logging.DEBUG)


def _version_text() -> str:
    from aerokit import __version__

    return f"aerokit {__version__}"


@click.group(context_settings=_CONTEXT)
@click.version_option(message="%(version)s", version=None, package_name="aerokit")
def cli():
    """aerokit: minimum lap time of a car with active aerodynamics.

    \b
    Examples:
      aerokit run configs/quickstart.toml            solve the quick-start circuit
      aerokit run configs/paper/c1.toml -o c1.h5     the study's static-wing car on Catalunya
      aerokit show c1.h5                             summary of a result file
      aerokit plot c4.h5 --baseline c1.h5            figures (Figs. 7-12 of the study)
      aerokit report c4.h5 --baseline c1.h5 -o r.html  one self-contained HTML report
      aerokit plugins                                installed devices, tyres, powertrains, tracks
      aerokit tracks                                 tracks found on the search path

    Tracks are found by name in $AEROKIT_TRACK_PATH, then in the user data folder, then among
    aerokit's generated circuits; a path to a CSV file works too.
    """


@cli.command(context_settings=_CONTEXT)
@click.argument("config", type=click.Path(path_type=Path, dir_okay=False), metavar="CONFIG.toml")
@click.option("-o", "--output", type=click.Path(path_type=Path, dir_okay=False), metavar="OUT.h5",
              help="result file (default: results/<config name>.h5)")
@click.option("--overwrite", is_flag=True, help="replace OUT.h5 if it exists")
@click.option("--disable-plugin", "disabled", multiple=True, metavar="NAME",
              help="skip this plugin: NAME, or DIST:NAME for one distribution's (repeatable)")
@click.option("--max-iter", type=click.IntRange(min=0), help="IPOPT iteration limit per stage")
@click.option("--max-wall-time", type=click.FloatRange(min=0, min_open=True), metavar="SECONDS",
              help="stop the run after this long")
@click.option("--init", "init", type=click.Path(path_type=Path, dir_okay=False, exists=True), metavar="RESULT.h5",
              help="start from a previous result of the same problem")
@click.option("-v", "--verbose", is_flag=True, help="show IPOPT's own output")
@click.option("-q", "--quiet", is_flag=True, help="no progress display, summary only")
@click.option("--repair", is_flag=True, help="fix a few bad rows of the track file (each change is reported)")
@click.option("--sensitivity", "sens_keys", multiple=True, metavar="KEY",
              help="also report d(lap time)/d(value) of this config value, e.g. tyre.mu0, aero.nominal.CD, "
                   "vehicle.mass+vehicle.sprung_mass (repeatable; adds to [sensitivities] values)")
@_hsl_option
@click.option("--ipopt-log", type=click.Path(path_type=Path, dir_okay=False), metavar="FILE",
              help="write IPOPT's own log of every stage to FILE (replaced; a configuration cannot set it)")
def run(config, output, overwrite, disabled, max_iter, max_wall_time, init, verbose, quiet, repair, sens_keys,
        hsl_library, ipopt_log):
    """Solve the minimum-lap-time problem described by CONFIG.toml and write OUT.h5.

    Shows live IPOPT progress (iteration, objective, infeasibility, time) and ends with a summary
    of the lap time, solver figures and optimised setup. The file is written atomically; if IPOPT
    does not converge it is still written, marked success = false, and the exit code is 3.

    With --sensitivity (or a [sensitivities] table), the summary and the file also give the
    derivative of the lap time with respect to config values, from the solution's multipliers
    (no extra solve).

    A solution that converged but is not physically valid (negative friction coefficient,
    wheel loads outside the tyre's range, grip usage outside 0-1, dynamics that cannot be
    re-integrated) is also written with success = false, and the exit code is 3.

    \b
    Examples:
      aerokit run configs/quickstart.toml -o quick.h5
      aerokit run configs/quickstart.toml --sensitivity tyre.mu0 --sensitivity aero.nominal.CD
    """
    out, err = _consoles()
    from aerokit.core.contract.errors import AerokitError, Interrupted, SolveFailed

    try:
        from aerokit.core.results.atomic import claim_output
        from aerokit.core.config.load import load_config
        from aerokit.core.results.hdf5 import read_result, write_result
        from aerokit.core.studies.run import run as run_problem
        from aerokit.report import summary

        ps = _plugins(disabled, err)
        local = _local_options(hsl_library, ipopt_log)
        if verbose:
            _show_native_messages(err)
        cfg = _with_repair(load_config(config, ps.registry), repair).with_sensitivities(sens_keys)
        output = output or Path("results") / f"{config.stem}.h5"
        if output.exists() and not overwrite:
            raise click.UsageError(f"{output} already exists; choose another name with -o or pass --overwrite")
        with claim_output(output, overwrite=overwrite):  # writable, and no other run writes it, before solving
            init_result = read_result(init) if init else None
            command = "aerokit " + " ".join(shlex.quote(a) for a in sys.argv[1:])
            with _progress(err, quiet or verbose) as prog:
                try:
                    result = run_problem(cfg, ps, command=command, verbose=verbose, progress=prog.update,
                                         on_stage=prog.stage, max_iter=max_iter, max_wall_time=max_wall_time,
                                         init=init_result, local=local)
                    failed = None
                except SolveFailed as exc:
                    result, failed = exc.result, exc
            if result is not None:
                write_result(result, output, overwrite=overwrite)
        if result is not None:
            out.print(summary(result))
            out.print(f"result written to [bold]{escape(str(output))}[/]")
        if failed is not None:
            raise failed
    except (Interrupted, KeyboardInterrupt) as exc:  # Ctrl-C or SIGTERM
        _exit_interrupted(err, exc, "no result was written")
    except AerokitError as exc:
        _fail(err, exc)


class _progress:
    """Live IPOPT progress on stderr (a context manager; does nothing when quiet)."""

    def __init__(self, console: Console, quiet: bool):
        self.console = console
        self.quiet = quiet
        self._live = None
        self._stage = "starting"

    def __enter__(self):
        if not self.quiet:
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
        self._stage = name
        if self._live is not None:
            self._live.update(self._task, description=f"[bold]{escape(name)}[/]")

    def update(self, p):
        if self._live is not None:
            self._live.update(self._task, description=(
                f"[bold]{escape(p.stage)}[/]  iter {p.iteration:4d}  objective {p.objective:10.4f}  "
                f"infeasibility {p.infeasibility:8.2e}  {p.elapsed:6.1f} s"))


@cli.command(context_settings=_CONTEXT)
@click.argument("result", type=click.Path(path_type=Path, dir_okay=False), metavar="RESULT.h5")
@click.option("--json", "as_json", is_flag=True, help="print the summary as JSON")
def show(result, as_json):
    """Print the summary of a result file (lap time, solver status, setup)."""
    out, err = _consoles()
    from aerokit.core.contract.errors import AerokitError

    try:
        from aerokit.core.results.hdf5 import read_result
        from aerokit.report import summary

        res = read_result(result)
        if as_json:
            click.echo(json.dumps(res.summary(), indent=2))
        else:
            out.print(summary(res, title=escape(str(result))))
    except AerokitError as exc:
        _fail(err, exc)


@cli.command(context_settings=_CONTEXT)
@click.argument("config", type=click.Path(path_type=Path, dir_okay=False), metavar="CONFIG.toml")
@click.option("--steps", default="20,10,5", show_default=True, metavar="S1,S2,...",
              help="grid steps in metres (solved coarse to fine, each from the previous solution)")
@click.option("-o", "--output", "out_dir", type=click.Path(path_type=Path, file_okay=False),
              default=Path("results/convergence"), show_default=True, metavar="DIR",
              help="folder for one result file per step (CONFIG-<step>m.h5)")
@click.option("--overwrite", is_flag=True, help="replace existing result files")
@click.option("--json", "as_json", is_flag=True, help="print the table as JSON")
@click.option("--disable-plugin", "disabled", multiple=True, metavar="NAME",
              help="skip this plugin: NAME, or DIST:NAME for one distribution's (repeatable)")
@click.option("-q", "--quiet", is_flag=True, help="no progress display")
@_hsl_option
def convergence(config, steps, out_dir, overwrite, as_json, disabled, quiet, hsl_library):
    """Grid study (the study's Figure 6): solve CONFIG at several steps and show how the lap time
    converges. The finest step is the reference.

    \b
    Example:
      aerokit convergence configs/quickstart.toml --steps 20,10,5,2.5
    """
    out, err = _consoles()
    from aerokit.core.contract.errors import AerokitError

    try:
        from rich.table import Table

        from aerokit.core.config.load import load_config
        from aerokit.core.studies.convergence import convergence_table, run_convergence

        try:
            step_list = [float(x) for x in steps.split(",") if x.strip()]
        except ValueError:
            raise click.BadParameter(f"{steps!r}: give grid steps in metres separated by commas, e.g. 20,10,5",
                                     param_hint="--steps") from None
        ps = _plugins(disabled, err)
        cfg = load_config(config, ps.registry)
        with _progress(err, quiet or as_json) as prog:
            def started(step):
                prog.stage(f"step {step:g} m")
                if not (quiet or as_json):
                    err.print(f"solving at {step:g} m")

            points = run_convergence(cfg, step_list, ps, out_dir, overwrite=overwrite, on_start=started,
                                     progress=prog.update, local=_local_options(hsl_library))
        rows = convergence_table(points)
        if as_json:
            click.echo(json.dumps({"config": str(config), "rows": rows}, indent=2))
        else:
            tbl = Table(title=f"grid convergence: {escape(str(config))}")
            for col in ("step m", "N", "vars", "iter", "wall s", "lap s", "vs finest %", "defect", "status"):
                tbl.add_column(col, justify="right", no_wrap=True)
            for r in rows:
                if "laptime_s" not in r:
                    tbl.add_row(f"{r['step_m']:g}", *[""] * 7, "[red]failed[/]")
                    continue
                tbl.add_row(f"{r['step_m']:g}", str(r["intervals"]), str(r["variables"]), str(r["iterations"]),
                            f"{r['wall_time_s']:.1f}", f"{r['laptime_s']:.3f}",
                            f"{r.get('laptime_diff_percent', float('nan')):+.4f}",
                            f"{r['dynamics_defect']:.2g}" if r.get("dynamics_defect") is not None else "",
                            "[green]ok[/]" if r["success"] else "[red]not converged[/]")
            out.print(tbl)
        if any(r.get("error") for r in rows):
            for r in rows:
                if r.get("error"):
                    err.print(f"[bold red]{r['step_m']:g} m:[/] {escape(r['error'])}")
            sys.exit(3)
    except AerokitError as exc:
        _fail(err, exc)


@cli.command(context_settings=_CONTEXT)
@click.argument("configs", nargs=-1, required=True, type=click.Path(path_type=Path, dir_okay=False),
                metavar="CONFIG.toml...")
@click.option("-o", "--output", "out_dir", type=click.Path(path_type=Path, file_okay=False), default=Path("results"),
              show_default=True, metavar="DIR", help="folder for one result file per configuration")
@click.option("--overwrite", is_flag=True, help="replace existing result files")
@click.option("--no-warm-start", is_flag=True, help="start every configuration from aerokit's own initial guess")
@click.option("--json", "as_json", is_flag=True, help="print the tables as JSON")
@click.option("--disable-plugin", "disabled", multiple=True, metavar="NAME",
              help="skip this plugin: NAME, or DIST:NAME for one distribution's (repeatable)")
@click.option("-q", "--quiet", is_flag=True, help="no progress display")
@_hsl_option
def study(configs, out_dir, overwrite, no_warm_start, as_json, disabled, quiet, hsl_library):
    """Solve several configurations and compare them (the study's Tables 6 and 7).

    Every configuration is validated before the first solve. Each later configuration starts
    from the fastest converged result so far (unless --no-warm-start); the first is the
    baseline of the deltas.

    \b
    Example:
      aerokit study configs/paper/c1.toml configs/paper/c2.toml configs/paper/c3.toml \\
                    configs/paper/c4.toml -o results/
    """
    out, err = _consoles()
    from aerokit.core.contract.errors import AerokitError

    try:
        from aerokit.core.results.compare import comparison
        from aerokit.core.studies.study import run_study
        from aerokit.report import comparison_tables

        ps = _plugins(disabled, err)
        local = _local_options(hsl_library)
        with _progress(err, quiet or as_json) as prog:
            def started(cfg, init):
                msg = f"{cfg}" + (f" (from {init})" if init else "")
                prog.stage(msg)
                if not (quiet or as_json):
                    err.print(f"solving {escape(msg)}")

            entries = run_study(list(configs), ps, out_dir, warm_start=not no_warm_start, overwrite=overwrite,
                                on_start=started, progress=prog.update, local=local)
        done = [(Path(e.config).stem, e.result) for e in entries if e.result is not None]
        data = comparison(done)
        data["runs"] = [{"config": e.config, "output": str(e.output) if e.result is not None else None,
                         "error": e.error, "warm_started_from": e.warm_started_from,
                         "wall_time_s": e.result.solver.wall_time if e.result else None,
                         "iterations": e.result.solver.iterations if e.result else None} for e in entries]
        if as_json:
            click.echo(json.dumps(data, indent=2))
        else:
            out.print(comparison_tables(data))
            for e in entries:
                if e.error:
                    err.print(f"[bold red]{escape(e.config)}:[/] {escape(e.error)}")
        if any(e.error for e in entries):
            sys.exit(3)
    except AerokitError as exc:
        _fail(err, exc)


@cli.command(context_settings=_CONTEXT)
@click.argument("sweep_file", type=click.Path(path_type=Path, dir_okay=False), metavar="SWEEP.toml")
@click.option("--scheduler", metavar="ADDRESS",
              help="a running Dask scheduler, e.g. tcp://host:8786 (default: a local cluster on this machine)")
@click.option("--workers", type=click.IntRange(min=1), default=2, show_default=True,
              help="worker processes of the local cluster (one solve each)")
@click.option("--serial", is_flag=True, help="solve the points one after another in this process (no Dask)")
@click.option("--json", "as_json", is_flag=True, help="print the index rows as JSON")
@click.option("--disable-plugin", "disabled", multiple=True, metavar="NAME",
              help="skip this plugin: NAME, or DIST:NAME for one distribution's (repeatable)")
@click.option("-q", "--quiet", is_flag=True, help="no progress display")
@_hsl_option
@click.option("--ipopt-logs", is_flag=True, help="write IPOPT's log of each point beside its result "
              "(OUTPUT/points/<id>.ipopt.log)")
def sweep(sweep_file, scheduler, workers, serial, as_json, disabled, quiet, hsl_library, ipopt_logs):
    """Solve a grid of parameter values x configurations x tracks, in parallel.

    SWEEP.toml names the base configuration(s), optionally tracks, and values for any config
    key path; every combination is a point. Each point writes OUTPUT/points/<id>.h5 (and the
    <id>.toml it was solved from); OUTPUT/index.csv lists inputs, status and lap time and is
    rewritten after every point. A rerun skips points already done; a failed point is recorded
    with its error and the others carry on. Each point starts from the nearest solved point of
    the same configuration and track (warm start); docs/sweeps.md has the details.

    \b
    SWEEP.toml:
      config = "../configs/quickstart.toml"   # or configs = ["c1.toml", "c4.toml"]
      tracks = ["quickstart"]                 # optional: replaces each config's [track]
      output = "results/my-sweep"             # optional (default results/sweep-<file name>)
      [parameters]
      "devices.rear_wing.angle" = [4.0, 8.0]  # a fixed rear-wing angle
      "powertrain.brake_balance" = [0.66, 0.70]

    \b
    With a remote scheduler, the workers must see the output folder at the same path, and a
    --hsl-library path must exist on every worker (without it, each worker's own
    $AEROKIT_HSL_LIBRARY applies). Points' configurations can name no library and no log file.
    Exit code 0 if every point converged, 3 if some did not or failed.

    \b
    Examples:
      aerokit sweep configs/sweeps/quickstart-wing-brake.toml
      aerokit sweep my.toml --scheduler tcp://10.0.0.5:8786
      aerokit compare results/my-sweep/index.csv     # lap time against the swept values
    """
    out, err = _consoles()
    from aerokit.core.contract.errors import AerokitError

    try:
        from aerokit.core.studies.sweep.runner import run_sweep
        from aerokit.core.studies.sweep.spec import load_sweep
        from aerokit.report import sweep_table

        spec = load_sweep(sweep_file)
        ps = _plugins(disabled, err)
        if hsl_library is not None:
            hsl_library = _local_options(hsl_library).hsl_library  # checked (and made absolute) here
        state = {"done": 0, "failed": 0}
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, \
            TimeRemainingColumn

        prog = Progress(TextColumn("[bold]sweep[/]"), BarColumn(), MofNCompleteColumn(),
                        TextColumn("{task.fields[failed]} failed"), TimeElapsedColumn(), TextColumn("ETA"),
                        TimeRemainingColumn(), console=err, disable=quiet or as_json, transient=False)
        with prog:
            task = {}

            def started(n_todo, n_skipped):
                if n_skipped and not (quiet or as_json):
                    err.print(f"{n_skipped} point(s) already done in {escape(str(spec.output))}: skipped")
                task["id"] = prog.add_task("sweep", total=n_todo, failed=0)

            def finished(row):
                state["done"] += 1
                if row["status"] != "ok":
                    state["failed"] += 1
                    if not (quiet or as_json):
                        err.print(f"[yellow]point {escape(row['point'])}:[/] {escape(row['status'])}: "
                                  f"{escape(str(row.get('error'))[:300])}")
                prog.update(task["id"], advance=1, failed=state["failed"])

            outcome = run_sweep(spec, ps.registry, scheduler=scheduler, workers=workers, serial=serial,
                                disabled=disabled, on_start=started, on_point=finished, hsl_library=hsl_library,
                                ipopt_logs=ipopt_logs)
        rows = list(outcome.rows)
        if as_json:
            click.echo(json.dumps({"index": str(outcome.index), "wall_time_s": outcome.wall_time,
                                   "skipped": outcome.skipped, "rows": rows}, indent=2, default=str))
        else:
            out.print(sweep_table(rows, title=f"sweep {escape(str(sweep_file))}"))
            n_ok = sum(r["status"] == "ok" for r in rows)
            out.print(f"{len(rows)} points: {n_ok} ok, {len(rows) - n_ok} not ok, {outcome.skipped} done earlier; "
                      f"{outcome.wall_time:.1f} s wall; index {escape(str(outcome.index))}")
        if any(r["status"] != "ok" for r in rows):
            sys.exit(3)
    except AerokitError as exc:
        _fail(err, exc)


@cli.command(context_settings=_CONTEXT)
@click.argument("results", nargs=-1, required=True, type=click.Path(path_type=Path, dir_okay=False),
                metavar="RESULT.h5...")
@click.option("--json", "as_json", is_flag=True, help="print the tables as JSON")
def compare(results, as_json):
    """Compare result files (Tables 6 and 7 of the study); the first is the baseline.

    Given a sweep index (OUTPUT/index.csv of `aerokit sweep`), lists its points instead: the
    swept values, status and lap time against the best point.
    """
    out, err = _consoles()
    from aerokit.core.contract.errors import AerokitError

    try:
        if len(results) == 1 and results[0].suffix.lower() == ".csv":
            from aerokit.core.results.sweep_index import index_keys, read_index
            from aerokit.report import sweep_table

            rows = read_index(results[0])
            if as_json:
                click.echo(json.dumps({"index": str(results[0]), "keys": index_keys(rows), "rows": rows},
                                      indent=2, default=str))
            else:
                out.print(sweep_table(rows, title=f"sweep index {escape(str(results[0]))}"))
            return
        from aerokit.core.results.hdf5 import read_result
        from aerokit.core.results.compare import comparison
        from aerokit.report import comparison_tables

        from aerokit.report import analysis_comparison, analysis_comparison_tables

        runs = [(p.stem, read_result(p)) for p in results]
        data = comparison(runs)
        try:
            data["analysis"] = analysis_comparison(runs)
        except ValueError as exc:  # e.g. results on different tracks: tables 6 and 7 still apply
            data["analysis"] = None
            err.print(f"[yellow]no corner or GG comparison:[/] {escape(str(exc))}")
        if as_json:
            click.echo(json.dumps(data, indent=2))
        else:
            out.print(comparison_tables(data))
            if data["analysis"]:
                out.print(analysis_comparison_tables(data["analysis"]))
    except AerokitError as exc:
        _fail(err, exc)


def _read_all(paths) -> list:
    """(label, Result) for each path; a missing or damaged file raises ResultFileError naming it."""
    from aerokit.core.results.hdf5 import read_result

    return [(p.stem, read_result(p)) for p in paths]


@cli.command(context_settings=_CONTEXT)
@click.argument("result", type=click.Path(path_type=Path, dir_okay=False), metavar="RESULT.h5|index.csv")
@click.option("--baseline", type=click.Path(path_type=Path, dir_okay=False), metavar="B.h5",
              help="draw the differences against this result (same track)")
@click.option("--out", "out_dir", type=click.Path(path_type=Path, file_okay=False), metavar="DIR",
              help="folder for the figures (default: figures/<RESULT name>)")
@click.option("--format", "fmt", type=click.Choice(["png", "svg", "pdf"]), default="png", show_default=True)
@click.option("--overwrite", is_flag=True, help="replace figures that already exist in DIR")
def plot(result, baseline, out_dir, fmt, overwrite):
    """Write every figure of RESULT.h5 (the study's Figs. 7-12) into DIR.

    Given a sweep index (index.csv), draws the lap time against each swept value instead.

    Racing line coloured by speed with corners and sectors; speed, Δspeed, Δtime, steering and
    wheel torque over distance; GG diagram with envelopes; aero controls and load transfer;
    the aero map's elements and the combined front/rear map. With --baseline the differences
    are against B.h5.

    \b
    Example:
      aerokit plot results/c4.h5 --baseline results/c1.h5 --out figs/ --format svg
    """
    out, err = _consoles()
    from aerokit.core.contract.errors import AerokitError

    try:
        if result.suffix.lower() == ".csv":  # a sweep index: lap time against each swept value
            from aerokit import plots
            from aerokit.core.results.sweep_index import read_index

            out_dir = out_dir or Path("figures") / result.parent.name
            paths = plots.save_sweep_figures(read_index(result), out_dir, fmt=fmt, overwrite=overwrite)
            for p in paths:
                out.print(f"wrote [bold]{escape(str(p))}[/]")
            return
        res = _read_all([result])[0][1]
        base = _read_all([baseline])[0][1] if baseline else None
        out_dir = out_dir or Path("figures") / result.stem
        from aerokit import plots

        if not overwrite:
            taken = [str(out_dir / f"{n}.{fmt}") for n in plots.FIGURES if (out_dir / f"{n}.{fmt}").exists()]
            if taken:
                raise click.UsageError(f"{', '.join(taken)} already exist; choose another --out or pass --overwrite")
        try:
            skipped: list[str] = []
            paths = plots.save_figures(res, out_dir, baseline=base, fmt=fmt, skipped=skipped)
        except ValueError as exc:  # e.g. results on different tracks
            raise click.UsageError(str(exc)) from None
        for p in paths:
            out.print(f"wrote [bold]{escape(str(p))}[/]")
        for s in skipped:
            err.print(f"[yellow]warning:[/] not drawn: {escape(s)}")
    except AerokitError as exc:
        _fail(err, exc)


@cli.command(context_settings=_CONTEXT)
@click.argument("results", nargs=-1, required=True, type=click.Path(path_type=Path, dir_okay=False),
                metavar="RESULT.h5...")
@click.option("--baseline", type=click.Path(path_type=Path, dir_okay=False), metavar="B.h5",
              help="the reference of every difference (default: the first of several results)")
@click.option("-o", "--output", type=click.Path(path_type=Path, dir_okay=False), required=True,
              metavar="REPORT.html", help="the report file")
@click.option("--overwrite", is_flag=True, help="replace REPORT.html if it exists")
@click.option("--title", help="the report's title")
def report(results, baseline, output, overwrite, title):
    """Write one self-contained HTML report of RESULT.h5... (opens offline, images embedded).

    Lap and sector times and the optimised setup (Tables 6 and 7 of the study), the GG envelope,
    the corner table with the time gained per corner and corner class, solver figures and every
    figure of `aerokit plot`. Differences are against --baseline, else the first result.

    \b
    Example:
      aerokit report results/c2.h5 results/c3.h5 results/c4.h5 --baseline results/c1.h5 -o study.html
    """
    out, err = _consoles()
    from aerokit.core.contract.errors import AerokitError

    try:
        from aerokit.htmlreport import build_report, write_report

        if output.exists() and not overwrite:
            raise click.UsageError(f"{output} already exists; choose another name with -o or pass --overwrite")
        runs = _read_all(results)
        base = _read_all([baseline])[0] if baseline else None
        try:
            html = build_report(runs, base, title=title)
        except ValueError as exc:  # e.g. results on different tracks
            raise click.UsageError(str(exc)) from None
        write_report(html, output, overwrite=overwrite)
        out.print(f"report written to [bold]{escape(str(output))}[/] ({len(html) / 1e6:.1f} MB)")
    except AerokitError as exc:
        _fail(err, exc)


@cli.group(context_settings=_CONTEXT, invoke_without_command=True)
@click.option("--json", "as_json", is_flag=True, help="print as JSON")
@click.option("--disable-plugin", "--disable", "disabled", multiple=True, metavar="NAME",
              help="skip this plugin (repeatable; or set AEROKIT_DISABLE_PLUGINS=a,b)")
@click.pass_context
def plugins(ctx, as_json, disabled):
    """List installed plugins: the components they register (kind, name, distribution, version),
    the hooks each plugin implements, and any plugin that failed to load.

    \b
    aerokit plugins new device NAME    write the skeleton of a new plugin package
    """
    if ctx.invoked_subcommand is not None:
        return
    out, err = _consoles()
    from aerokit.core.contract.errors import AerokitError

    try:
        ps = _plugins(disabled, err, quiet=as_json)
        if as_json:
            data = {"components": [{"kind": e.kind, "name": e.name, "plugin": e.plugin,
                                    "distribution": e.distribution, "version": e.version, "description": e.summary}
                                   for e in ps.registry.entries()],
                    "plugins": [{"name": p.name, "distribution": p.distribution, "version": p.version,
                                 "module": p.module, "hooks": list(p.hooks)} for p in ps.plugins],
                    "failures": [{"name": f.name, "distribution": f.distribution, "version": f.version,
                                  "error": f.error} for f in ps.failures],
                    "disabled": list(ps.disabled), "warnings": list(ps.warnings)}
            click.echo(json.dumps(data, indent=2))
            return
        from aerokit.report import plugin_table

        out.print(plugin_table(ps))
    except AerokitError as exc:
        _fail(err, exc)


@plugins.command("new", context_settings=_CONTEXT)
@click.argument("kind", type=click.Choice(["device", "tyre"]))
@click.argument("name")
@click.option("-d", "--directory", type=click.Path(file_okay=False, path_type=Path), default=Path("."),
              show_default=True, help="folder in which the package folder aerokit-NAME is created")
def plugins_new(kind, name, directory):
    """Write a plugin package skeleton: pyproject with an `aerokit` entry point, the component,
    contract tests (aerokit.testing) and a README.

    \b
    Example:
      aerokit plugins new device gurney_flap && pip install -e ./aerokit-gurney-flap
    """
    out, err = _consoles()
    from aerokit.core.contract.errors import AerokitError
    from aerokit.scaffold import new_plugin

    try:
        files = new_plugin(kind, name, directory)
    except AerokitError as exc:
        raise click.UsageError(str(exc)) from None
    root = files[0].parent
    for f in files:
        out.print(f"wrote {escape(str(f))}")
    out.print(f"next: pip install -e {escape(str(root))} && pytest {escape(str(root / 'tests'))}")


@cli.command(context_settings=_CONTEXT)
@click.option("--json", "as_json", is_flag=True, help="print as JSON")
def tracks(as_json):
    """List the tracks aerokit can open by name (search path and generated circuits)."""
    out, err = _consoles()
    from aerokit.core.contract.errors import AerokitError

    try:
        from rich.table import Table

        from aerokit.core.host.tracks import TRACK_PATH_ENV, search_path

        ps = _plugins((), err, quiet=as_json)
        paths = search_path()
        infos = [i for e in ps.registry.entries("track") for i in e.obj.available(paths)]
        if as_json:
            click.echo(json.dumps({"search_path": [str(p) for p in paths],
                                   "tracks": [{"name": i.name, "source": i.source, "location": i.location}
                                              for i in infos]}, indent=2))
            return
        tbl = Table(title="tracks")
        for col in ("name", "source", "location"):
            tbl.add_column(col)
        for i in infos:
            tbl.add_row(escape(i.name), escape(i.source), escape(i.location))
        out.print(tbl)
        out.print(f"search path (${TRACK_PATH_ENV}, then the user folder): "
                  + ", ".join(escape(str(p)) for p in paths))
    except AerokitError as exc:
        _fail(err, exc)


@cli.command(context_settings=_CONTEXT)
@click.argument("config", type=click.Path(path_type=Path, dir_okay=False), metavar="CONFIG.toml")
@click.option("--disable-plugin", "disabled", multiple=True, metavar="NAME",
              help="skip this plugin: NAME, or DIST:NAME for one distribution's (repeatable)")
@click.option("--repair", is_flag=True, help="fix a few bad rows of the track file and list each change")
def check(config, disabled, repair):
    """Validate CONFIG.toml and print the resolved configuration and problem size, without solving."""
    out, err = _consoles()
    from aerokit.core.contract.errors import AerokitError

    try:
        from aerokit.core.config.load import load_config
        from aerokit.core.ocp.build import build_problem

        ps = _plugins(disabled, err)
        cfg = _with_repair(load_config(config, ps.registry), repair)
        prob = build_problem(cfg, ps)
        out.print(escape(cfg.text))
        for note in getattr(prob.track, "repairs", ()):
            out.print(f"[yellow]repaired[/] {escape(note)}")
        out.print(f"[green]ok[/]: {prob.layout.N} intervals of {prob.mesh.step:.2f} m on {escape(prob.track.name)} "
                  f"({prob.track.length:.0f} m); {prob.n_w} variables, {prob.n_g} constraints")
    except AerokitError as exc:
        _fail(err, exc)


@cli.group(context_settings=_CONTEXT)
def aero():
    """Aero maps: fit Eq. (25) polynomials to CFD samples."""


@aero.command("fit", context_settings=_CONTEXT)
@click.argument("samples", type=click.Path(path_type=Path, dir_okay=False, exists=True), metavar="SAMPLES.csv")
@click.option("--order", type=click.IntRange(1, 9), default=2, show_default=True, help="polynomial order N")
@click.option("--element", default="NEW", show_default=True, help="element name in the map")
@click.option("-o", "--output", type=click.Path(path_type=Path, dir_okay=False), metavar="MAP.toml",
              help="write the element as TOML (to add to an aero-map file)")
@click.option("--json", "as_json", is_flag=True, help="print the fit as JSON")
def aero_fit(samples, order, element, output, as_json):
    """Least-squares fit of each force component's increment over the angle (no constant term).

    SAMPLES.csv has a header 'angle' (deg) and columns among CL_front, CL_rear, CL_left,
    CL_right, CD, CS_front, CS_rear, each the increment at that angle. Prints the coefficients
    P(1..N) and the fit residuals; -o writes an [elements.NAME] table for an aero-map file.
    """
    out, err = _consoles()
    from aerokit.core.contract.errors import AerokitError

    try:
        from rich.table import Table

        from aerokit.core.config.aerofit import element_toml, fit, read_samples

        angle, values = read_samples(samples)
        fits = fit(angle, values, order)
        text = element_toml(element, angle, fits)
        if as_json:
            click.echo(json.dumps({"element": element, "range": [float(angle.min()), float(angle.max())],
                                   "fits": [{"component": f.component, "coefficients": list(f.coefficients),
                                             "rms": f.rms, "max_abs": f.max_abs, "r2": f.r2} for f in fits]},
                                  indent=2))
        else:
            tbl = Table(title=f"fit of {escape(samples.name)}: order {order}, {angle.size} samples")
            for col in ("component", "P(1..N)", "rms residual", "max residual", "R^2"):
                tbl.add_column(col)
            for f in fits:
                tbl.add_row(escape(f.component), ", ".join(f"{c:.4g}" for c in f.coefficients), f"{f.rms:.2e}",
                            f"{f.max_abs:.2e}", f"{f.r2:.5f}")
            out.print(tbl)
            out.print(escape(text))
        if output:
            from aerokit.core.results.atomic import write_text

            if output.exists():
                raise click.UsageError(f"{output} already exists")
            write_text(output, text)
    except AerokitError as exc:
        _fail(err, exc)


def _sigterm(signum, _frame):
    from aerokit.core.contract.errors import Interrupted

    raise Interrupted("SIGTERM received", signum)


def main():
    from aerokit.core.contract.errors import Interrupted

    if signal.getsignal(signal.SIGTERM) is not signal.SIG_IGN:  # SIGTERM unwinds like Ctrl-C
        signal.signal(signal.SIGTERM, _sigterm)
    try:
        _main()
    except (Interrupted, KeyboardInterrupt) as exc:  # outside `aerokit run` (which says what it kept)
        _exit_interrupted(Console(stderr=True, soft_wrap=True), exc,
                          "files finished before it are kept, none is left half-written")


def _main():
    import os

    from aerokit.core.host.plugins import add_commands, make_plugin_manager

    try:
        ps = make_plugin_manager()
    except Exception:  # e.g. two distributions declare one name: every command that loads plugins says so
        ps = None
    if ps is not None:
        err = Console(stderr=True, soft_wrap=True)
        for f in add_commands(ps, cli):
            _warn_failure(err, f)
    try:
        cli(standalone_mode=True)
    except Exception as exc:  # an aerokit bug: say so plainly, keep the traceback for AEROKIT_DEBUG=1
        if os.environ.get("AEROKIT_DEBUG"):
            raise
        Console(stderr=True, soft_wrap=True).print(
            f"[bold red]internal error[/] ({type(exc).__name__}): {escape(str(exc))}\n"
            "This is a bug in aerokit or a plugin, not in your input. Rerun with AEROKIT_DEBUG=1 for the "
            "traceback and please report it.")
        sys.exit(1)
