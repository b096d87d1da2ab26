"""``aerokit run`` and ``aerokit check``: one configuration, solved or only checked."""

from __future__ import annotations

import json
import shlex
import sys
from pathlib import Path

import click

from aerokit.presentation.safetext import escape, escape_line

from .common import (CONTEXT, SolveProgress, disable_plugin_option, hsl_option, load_plugins, local_options,
                     refuse_existing, reports_errors, sensitivity_units, set_option, start_logging, stdout_folder,
                     with_sets)

repair_option = click.option("--repair", is_flag=True,
                             help="fix a few bad rows of the track file (each change is reported)")


def _load(config: Path, ps, repair: bool):
    """The configuration of CONFIG.toml, with track.repair set when --repair was given."""
    from aerokit.core.config.load import load_config

    cfg = load_config(config, ps.registry)
    return cfg.with_value("track.repair", True) if repair else cfg


@click.command(context_settings=CONTEXT)
@click.argument("config", type=click.Path(path_type=Path, dir_okay=False), metavar="CONFIG.toml")
@click.option("-o", "--output", type=click.Path(path_type=Path, dir_okay=False), metavar="OUT.h5",
              help="result file (default: results/<config name>.h5)")
@click.option("--overwrite", is_flag=True, help="replace OUT.h5 if it exists")
@set_option
@disable_plugin_option
@click.option("--max-iter", type=click.IntRange(min=0, max=2**31 - 1), help="IPOPT iteration limit per stage")
@click.option("--max-wall-time", type=click.FloatRange(min=0, min_open=True), metavar="SECONDS",
              help="stop the run after this long")
@click.option("--init", "init", type=click.Path(path_type=Path, dir_okay=False, exists=True), metavar="RESULT.h5",
              help="start from a previous result of the same problem")
@click.option("-v", "--verbose", is_flag=True,
              help="show IPOPT's own output and the debug messages of aerokit, CasADi and IDAS")
@click.option("-q", "--quiet", is_flag=True, help="no progress, warnings only, then the summary")
@click.option("--json", "as_json", is_flag=True,
              help="print the summary as JSON (as `aerokit show --json`, with the result file); no progress")
@repair_option
@click.option("--sensitivity", "sens_keys", multiple=True, metavar="KEY",
              help="also report d(lap time)/d(value) of this config value, e.g. tyre.mu0, aero.nominal.CD, "
                   "vehicle.mass+vehicle.sprung_mass (repeatable; adds to [sensitivities] values)")
@hsl_option
@click.option("--ipopt-log", type=click.Path(path_type=Path, dir_okay=False), metavar="FILE",
              help="write IPOPT's own log of every stage to FILE (a new file, mode 0600, in place of a file there; "
                   "never through a symbolic link; a configuration cannot set it)")
@reports_errors(interrupted="no result was written")
def run(out, err, config, output, overwrite, sets, disabled, max_iter, max_wall_time, init, verbose, quiet, as_json,
        repair, sens_keys, hsl_library, ipopt_log):
    """Solve the minimum-lap-time problem described by CONFIG.toml and write OUT.h5.

    Shows IPOPT's progress (iteration, objective, infeasibility, time) on stderr, live on a
    terminal, else as a line at each stage and every 10 iterations; ends with a summary of the
    lap time, solver figures and optimised setup. The file is written atomically; if IPOPT
    does not converge it is still written, marked success = false, and the exit code is 3.

    With --sensitivity (or a [sensitivities] table), the summary and the file also give the
    derivative of the lap time with respect to config values, from the solution's multipliers
    (no extra solve).

    A solution that converged but is not physically valid (negative friction coefficient,
    wheel loads outside the tyre's range, grip usage outside 0-1, dynamics that cannot be
    re-integrated) is also written with success = false, and the exit code is 3.

    --set KEY=VALUE sets a value of the configuration by its key path (the result file records
    the configuration with it).

    The re-integration check runs in one thread per core this process may use (at most 8);
    AEROKIT_THREADS=N sets the count, e.g. 1 for many runs side by side.

    \b
    Examples:
      aerokit run configs/quickstart.toml -o quick.h5
      aerokit run configs/quickstart.toml --set devices.rear_wing.angle=6 --set grid.step=20
      aerokit run configs/quickstart.toml --sensitivity tyre.mu0 --sensitivity aero.nominal.CD
    """
    from aerokit.core.contract.errors import SolveFailed
    from aerokit.core.results.atomic import claim_output
    from aerokit.core.results.hdf5 import read_result, write_result
    from aerokit.core.solve.ipopt import IpoptLog, check_log_path
    from aerokit.core.studies.run import run as run_problem
    from aerokit.presentation.console import summary

    start_logging(err, verbose=verbose, quiet=quiet or as_json)
    ps = load_plugins(disabled, err)
    log_path = check_log_path(ipopt_log) if ipopt_log is not None else None  # a link is refused before solving
    local = local_options(hsl_library, ipopt_log)
    cfg = with_sets(_load(config, ps, repair), sets).with_sensitivities(sens_keys)
    output = output or Path("results") / f"{config.stem}.h5"
    refuse_existing(output, overwrite)
    with claim_output(output, overwrite=overwrite):  # writable, and no other run writes it, before solving
        init_result = read_result(init) if init else None
        log = IpoptLog.create(log_path) if log_path is not None else None  # created here, never followed
        if log is not None:
            local = log.options(local)
        command = "aerokit " + " ".join(shlex.quote(a) for a in sys.argv[1:])
        with SolveProgress(err, quiet or as_json, verbose=verbose) as prog:
            try:
                result = run_problem(cfg, ps, command=command, verbose=verbose, progress=prog.update,
                                     on_stage=prog.stage, max_iter=max_iter, max_wall_time=max_wall_time,
                                     init=init_result, local=local)
                failed = None
            except SolveFailed as exc:
                result, failed = exc.result, exc
        if result is not None:
            write_result(result, output, overwrite=overwrite)
    lost = log.lost() if log is not None and result is not None else None  # IPOPT ran: its log should be there
    if lost:  # e.g. the device filled up: IPOPT does not say so
        err.print(f"[yellow]warning:[/] {escape(lost)}")
    if result is not None and as_json:
        click.echo(json.dumps({**result.summary(), "result_file": str(output)}, indent=2))
    elif result is not None:
        out.print(summary(result, units=sensitivity_units(result, cfg)))
        out.print(f"result written to [bold]{escape(str(output))}[/]")
    if failed is not None:
        raise failed


@click.command(context_settings=CONTEXT)
@click.argument("config", type=click.Path(path_type=Path, dir_okay=False), metavar="CONFIG.toml")
@click.option("-o", "--output", type=click.Path(path_type=Path, dir_okay=False), metavar="RESOLVED.toml",
              help="write the resolved configuration to this file (paths in it relative to its folder) "
                   "instead of to stdout")
@click.option("--overwrite", is_flag=True, help="replace RESOLVED.toml if it exists")
@set_option
@disable_plugin_option
@repair_option
@click.option("--defaults", "show_defaults", is_flag=True,
              help="also list the defaults filled in (on stderr): every value that no file of the configuration sets")
@click.option("--json", "as_json", is_flag=True,
              help="print the outcome as JSON: valid or the problems, the resolved configuration, the problem size")
@reports_errors()
def check(out, err, config, output, overwrite, sets, disabled, repair, show_defaults, as_json):
    """Validate CONFIG.toml and print the resolved configuration and problem size, without solving.

    The resolved configuration (every file it extends merged, --set applied, every key) is the
    only thing written to stdout, as TOML that `aerokit run` takes: `aerokit check C.toml >
    r.toml && aerokit run r.toml` solves the same problem. Its file paths (aero map, track file)
    are relative to the folder of the file stdout is redirected to (else to the current folder);
    with -o, to the folder of RESOLVED.toml. The outcome (ok, the problem size), repairs,
    warnings and the --defaults table go to stderr.

    With --json, stdout is one JSON document instead (paths absolute); an invalid configuration
    prints {"valid": false, "problems": [...]} (each naming the file and the key) and exits
    with 2 as without it.

    \b
    Examples:
      aerokit check configs/quickstart.toml --defaults
      aerokit check configs/quickstart.toml --set grid.step=20 -o resolved.toml
    """
    from aerokit.core.config.defaults import filled_defaults
    from aerokit.core.contract.errors import ConfigError, PluginError, TrackError
    from aerokit.core.ocp.build import build_problem
    from aerokit.core.results.atomic import write_text
    from aerokit.presentation.listings import defaults_table

    if output is not None:
        refuse_existing(output, overwrite)
    ps = load_plugins(disabled, err, quiet=as_json)
    try:
        cfg = with_sets(_load(config, ps, repair), sets)
        prob = build_problem(cfg, ps)
    except (ConfigError, PluginError, TrackError) as exc:
        if as_json:
            problems = exc.problems if isinstance(exc, ConfigError) else [str(exc)]
            click.echo(json.dumps({"config": str(config), "valid": False, "problems": problems}, indent=2))
            sys.exit(exc.exit_code)
        raise
    repairs = list(getattr(prob.track, "repairs", ()))
    defaults = filled_defaults(cfg) if show_defaults else None
    if as_json:
        data = {"config": str(config), "valid": True, "track": prob.track.name, "track_length_m": prob.track.length,
                "intervals": prob.layout.N, "step_m": prob.mesh.step, "n_variables": prob.n_w,
                "n_constraints": prob.n_g, "repairs": repairs,
                "warnings": list(getattr(prob.track, "warnings", ())), "resolved": cfg.data}
        if defaults is not None:
            data["defaults"] = defaults
        click.echo(json.dumps(data, indent=2, default=str))
        return
    if output is not None:
        write_text(output, cfg.document.text_relative_to(output.parent), overwrite=overwrite)
    else:
        click.echo(cfg.document.text_relative_to(stdout_folder()), nl=False)
    if defaults is not None:
        err.print(defaults_table(defaults, title=f"defaults filled in (set by no file of {escape(str(config))})"))
    for note in repairs:
        err.print(f"[yellow]repaired[/] {escape(note)}")
    for warning in getattr(prob.track, "warnings", ()):
        err.print(f"[yellow]warning:[/] {escape(warning)}")
    if output is not None:
        err.print(f"resolved configuration written to [bold]{escape(str(output))}[/]")
    g = cfg.grid
    if g.mesh == "adaptive":  # the mesh is placed when the run starts; the size shown is grid.step's
        solves = f"at most {g.max_rounds} solve" + ("s" if g.max_rounds > 1 else "")
        until = f", until the lap changes by less than {g.tolerance:g}" if g.max_rounds > 1 else ""
        err.print(f"[green]ok[/]: adaptive mesh on {escape_line(prob.track.name)} ({prob.track.length:.0f} m): intervals "
                  f"of {g.min_step:g} to {g.max_step:g} m, {solves}{until}; at a uniform {prob.mesh.step:.2f} m it "
                  f"would be {prob.n_w} variables, {prob.n_g} constraints")
        return
    err.print(f"[green]ok[/]: {prob.layout.N} intervals of {prob.mesh.step:.2f} m on {escape_line(prob.track.name)} "
              f"({prob.track.length:.0f} m); {prob.n_w} variables, {prob.n_g} constraints")
