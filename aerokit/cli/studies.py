"""``aerokit study``, ``aerokit convergence`` and ``aerokit sweep``: many solves, compared."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import click

from aerokit.presentation.safetext import escape

from .common import (SET_ORIGIN, CONTEXT, SolveProgress, load_plugins, local_options, many_solves_options,
                     overwrite_results_option, reports_errors, start_logging, with_sets)


@click.command(context_settings=CONTEXT)
@click.argument("config", type=click.Path(path_type=Path, dir_okay=False), metavar="CONFIG.toml")
@click.option("--steps", default="20,10,5", show_default=True, metavar="S1,S2,...",
              help="grid steps in metres (solved coarse to fine, each from the previous solution)")
@click.option("-o", "--output", "out_dir", type=click.Path(path_type=Path, file_okay=False),
              default=Path("results/convergence"), show_default=True, metavar="DIR",
              help="folder for one result file per step (CONFIG-<step>m.h5)")
@overwrite_results_option
@many_solves_options("print the table as JSON")
@reports_errors()
def convergence(out, err, config, steps, out_dir, overwrite, sets, as_json, disabled, quiet, verbose, hsl_library):
    """Grid study (the study's Figure 6): solve CONFIG at several steps and show how the lap time
    converges. The finest step is the reference. --set KEY=VALUE sets a value of CONFIG (at
    every step; grid.step is each step's own).

    \b
    Example:
      aerokit convergence configs/quickstart.toml --steps 20,10,5,2.5
      aerokit convergence configs/quickstart.toml --set devices.rear_wing.angle=6
    """
    from aerokit.core.config.load import load_config
    from aerokit.core.studies.convergence import convergence_table, run_convergence
    from aerokit.presentation.listings import convergence_view

    try:
        step_list = [float(x) for x in steps.split(",") if x.strip()]
    except ValueError:
        raise click.BadParameter(f"{steps!r}: give grid steps in metres separated by commas, e.g. 20,10,5",
                                 param_hint="--steps") from None
    start_logging(err, verbose=verbose, quiet=quiet or as_json)
    ps = load_plugins(disabled, err)
    cfg = with_sets(load_config(config, ps.registry), sets)
    with SolveProgress(err, quiet or as_json) as prog:
        def started(step):
            if prog.live:
                prog.stage(f"step {step:g} m")
            if not (quiet or as_json):
                err.print(f"solving at {step:g} m")

        points = run_convergence(cfg, step_list, ps, out_dir, overwrite=overwrite, on_start=started,
                                 progress=prog.update, local=local_options(hsl_library))
    rows = convergence_table(points)
    if as_json:
        click.echo(json.dumps({"config": str(config), "rows": rows}, indent=2))
    else:
        out.print(convergence_view(rows, title=f"grid convergence: {escape(str(config))}"))
    if any(r.get("error") for r in rows):
        for r in rows:
            if r.get("error"):
                err.print(f"[bold red]{r['step_m']:g} m:[/] {escape(r['error'])}")
        sys.exit(3)


@click.command(context_settings=CONTEXT)
@click.argument("configs", nargs=-1, required=True, type=click.Path(path_type=Path, dir_okay=False),
                metavar="CONFIG.toml...")
@click.option("-o", "--output", "out_dir", type=click.Path(path_type=Path, file_okay=False), default=Path("results"),
              show_default=True, metavar="DIR", help="folder for one result file per configuration")
@overwrite_results_option
@click.option("--no-warm-start", is_flag=True, help="start every configuration from aerokit's own initial guess")
@many_solves_options("print the tables as JSON")
@reports_errors()
def study(out, err, configs, out_dir, overwrite, no_warm_start, sets, as_json, disabled, quiet, verbose,
          hsl_library):
    """Solve several configurations and compare them (the study's Tables 6 and 7).

    Every configuration is validated before the first solve. Each later configuration starts
    from the fastest converged result so far (unless --no-warm-start); the first is the
    baseline of the deltas. --set KEY=VALUE sets a value in every configuration.

    \b
    Example:
      aerokit study configs/paper/c1.toml configs/paper/c2.toml configs/paper/c3.toml \\
                    configs/paper/c4.toml -o results/
    """
    from aerokit.core.results.compare import comparison
    from aerokit.core.studies.study import run_study
    from aerokit.presentation.console import comparison_tables
    from aerokit.presentation.listings import study_runs

    start_logging(err, verbose=verbose, quiet=quiet or as_json)
    ps = load_plugins(disabled, err)
    local = local_options(hsl_library)
    with SolveProgress(err, quiet or as_json) as prog:
        def started(cfg, init):
            msg = f"{cfg}" + (f" (from {init})" if init else "")
            if prog.live:
                prog.stage(msg)
            if not (quiet or as_json):
                err.print(f"solving {escape(msg)}")

        entries = run_study(list(configs), ps, out_dir, warm_start=not no_warm_start, overwrite=overwrite,
                            on_start=started, progress=prog.update, on_stage=None if prog.live else prog.stage,
                            local=local, overrides=sets, origin=SET_ORIGIN)
    from aerokit.analysis.additivity import additivity

    solved = [(Path(e.config).stem, e.result) for e in entries if e.result is not None]
    data = comparison(solved)
    data["additivity"] = additivity(solved)
    data["runs"] = study_runs(entries)
    if as_json:
        click.echo(json.dumps(data, indent=2))
    else:
        out.print(comparison_tables(data))
        for e in entries:
            if e.error:
                err.print(f"[bold red]{escape(e.config)}:[/] {escape(e.error)}")
    if any(e.error for e in entries):
        sys.exit(3)


@click.command(context_settings=CONTEXT)
@click.argument("sweep_file", type=click.Path(path_type=Path, dir_okay=False), metavar="SWEEP.toml")
@click.option("--scheduler", metavar="ADDRESS",
              help="a running Dask scheduler, e.g. tcp://host:8786 (default: a local cluster on this machine)")
@click.option("--workers", type=click.IntRange(min=1), default=2, show_default=True,
              help="worker processes of the local cluster (one solve each)")
@click.option("--serial", is_flag=True, help="solve the points one after another in this process (no Dask)")
@click.option("-o", "--output", "out_dir", type=click.Path(path_type=Path, file_okay=False), metavar="DIR",
              help="folder for the points and the index, instead of the sweep file's `output`")
@many_solves_options("print the index rows as JSON")
@click.option("--ipopt-logs", is_flag=True, help="write IPOPT's log of each point beside its result "
              "(OUTPUT/points/<id>.ipopt.log)")
@click.option("--max-points", type=click.IntRange(min=1), metavar="N",
              help="solve up to N points (default 10,000); a larger sweep is refused before anything is written")
@reports_errors(interrupted="the index keeps every point finished before it; run the sweep again to resume")
def sweep(out, err, sweep_file, scheduler, workers, serial, out_dir, sets, as_json, disabled, quiet, verbose,
          hsl_library, ipopt_logs, max_points):
    """Solve a grid of parameter values x configurations x tracks, in parallel.

    SWEEP.toml names the base configuration(s), optionally tracks, and values for any config
    key path; every combination is a point. Each point writes OUTPUT/points/<id>.h5 (and the
    <id>.toml it was solved from); OUTPUT/index.csv lists inputs, status and lap time and is
    rewritten after every point (a sweep replaces only an index it wrote itself). A rerun skips
    points already done; a failed point is recorded with its error and the others carry on.
    Each point starts from the nearest solved point of the same configuration and track (warm
    start); docs/sweeps.md has the details. More than 10,000 points need --max-points.
    --set KEY=VALUE sets a value of every base configuration (the swept values and tracks are
    set after it, so they win).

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
    Dask is an optional part: pip install 'aerokit[sweep]' (--serial needs none of it).
    Exit code 0 if every point converged, 3 if some did not or failed.

    \b
    Examples:
      aerokit sweep configs/sweeps/quickstart-wing-brake.toml
      aerokit sweep my.toml --scheduler tcp://10.0.0.5:8786
      aerokit sweep my.toml --serial -o results/my-sweep-2
      aerokit compare results/my-sweep/index.csv     # lap time against the swept values
    """
    from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn,
                               TimeRemainingColumn)

    from aerokit.core.studies.sweep.runner import require_dask, run_sweep
    from aerokit.core.studies.sweep.spec import MAX_POINTS, load_sweep
    from aerokit.progress import PlainProgress
    from aerokit.presentation.console import sweep_table

    start_logging(err, verbose=verbose, quiet=quiet or as_json)
    if not serial:
        require_dask()
    spec = load_sweep(sweep_file, output=out_dir, max_points=max_points or MAX_POINTS, overrides=sets,
                      origin=SET_ORIGIN)
    ps = load_plugins(disabled, err)
    if hsl_library is not None:
        hsl_library = local_options(hsl_library).hsl_library  # checked (and made absolute) here
    state = {"done": 0, "failed": 0, "todo": 0}
    shown = not (quiet or as_json)
    plain = PlainProgress() if shown and not err.is_terminal else None  # a line per point instead of a bar
    prog = Progress(TextColumn("[bold]sweep[/]"), BarColumn(), MofNCompleteColumn(),
                    TextColumn("{task.fields[failed]} failed"), TimeElapsedColumn(), TextColumn("ETA"),
                    TimeRemainingColumn(), console=err, disable=not shown or plain is not None, transient=False)
    with prog:
        task = {}

        def started(n_todo, n_skipped):
            state["todo"] = n_todo
            if n_skipped and shown:
                err.print(f"{n_skipped} point(s) already done in {escape(str(spec.output))}: skipped")
            if plain is not None:
                plain.line(f"sweep: {n_todo} point(s) to solve into {spec.output}")
            task["id"] = prog.add_task("sweep", total=n_todo, failed=0)

        def finished(row):
            state["done"] += 1
            if row["status"] != "ok":
                state["failed"] += 1
                if shown:
                    err.print(f"[yellow]point {escape(row['point'])}:[/] {escape(row['status'])}: "
                              f"{escape(str(row.get('error'))[:300])}")
            elif row.get("error"):  # e.g. IPOPT's log of the point could not be written
                err.print(f"[yellow]point {escape(row['point'])}:[/] {escape(str(row['error'])[:300])}")
            if plain is not None:
                lap = f", lap {row['laptime_s']:.3f} s" if row["status"] == "ok" else ""
                plain.line(f"point {row['point']} ({state['done']} of {state['todo']}): {row['status']}{lap}, "
                           f"{row.get('wall_s', float('nan')):.1f} s")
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
