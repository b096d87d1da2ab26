"""``aerokit show``, ``compare``, ``plot`` and ``report``: what finished result files say."""

from __future__ import annotations

import json
from pathlib import Path

import click

from aerokit.presentation.safetext import escape

from .common import CONTEXT, refuse_existing, reports_errors, sensitivity_units


def _read_all(paths) -> list:
    """(label, Result) for each path; a missing or damaged file raises ResultFileError naming it."""
    from aerokit.core.results.hdf5 import read_result

    return [(p.stem, read_result(p)) for p in paths]


def _expand_indexes(paths) -> list[Path]:
    """``paths`` with each sweep ``index.csv`` replaced by the result files of its solved points
    (relative paths read from the index's folder, so a moved results folder still reports)."""
    from aerokit.core.results.sweep_index import index_results

    out: list[Path] = []
    for p in paths:
        if p.suffix.lower() == ".csv":
            points = [f for _, f in index_results(p)]
            if not points:
                raise click.UsageError(f"{p}: the sweep index names no solved point to report")
            out += points
        else:
            out.append(p)
    return out


@click.command(context_settings=CONTEXT)
@click.argument("result", type=click.Path(path_type=Path, dir_okay=False), metavar="RESULT.h5")
@click.option("--json", "as_json", is_flag=True, help="print the summary as JSON")
@reports_errors()
def show(out, err, result, as_json):
    """Print the summary of a result file (lap time, solver status, setup)."""
    from aerokit.presentation.console import summary

    res = _read_all([result])[0][1]
    if as_json:
        click.echo(json.dumps(res.summary(), indent=2))
    else:
        out.print(summary(res, title=escape(str(result)), units=sensitivity_units(res)))


@click.command(context_settings=CONTEXT)
@click.argument("results", nargs=-1, required=True, type=click.Path(path_type=Path, dir_okay=False),
                metavar="RESULT.h5...")
@click.option("--json", "as_json", is_flag=True, help="print the tables as JSON")
@reports_errors()
def compare(out, err, results, as_json):
    """Compare result files (Tables 6 and 7 of the study); the first is the baseline.

    Given a sweep index (OUTPUT/index.csv of `aerokit sweep`), lists its points instead: the
    swept values, status and lap time against the best point.
    """
    if len(results) == 1 and results[0].suffix.lower() == ".csv":
        from aerokit.core.results.sweep_index import index_keys, read_index
        from aerokit.presentation.console import sweep_table

        rows = read_index(results[0])
        if as_json:
            click.echo(json.dumps({"index": str(results[0]), "keys": index_keys(rows), "rows": rows},
                                  indent=2, default=str))
        else:
            out.print(sweep_table(rows, title=f"sweep index {escape(str(results[0]))}"))
        return
    from aerokit.analysis.additivity import additivity
    from aerokit.core.results.compare import comparison
    from aerokit.presentation.console import analysis_comparison, analysis_comparison_tables, comparison_tables

    runs = _read_all(results)
    data = comparison(runs)
    data["additivity"] = additivity(runs)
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


@click.command(context_settings=CONTEXT, short_help="Write every figure of a result (the study's Figs. 7-12).")
@click.argument("result", type=click.Path(path_type=Path, dir_okay=False), metavar="RESULT.h5|index.csv")
@click.option("--baseline", type=click.Path(path_type=Path, dir_okay=False), metavar="B.h5",
              help="draw the differences against this result (same track)")
@click.option("--out", "out_dir", type=click.Path(path_type=Path, file_okay=False), metavar="DIR",
              help="folder for the figures (default: figures/<RESULT name>)")
@click.option("--format", "fmt", type=click.Choice(["png", "svg", "pdf"]), default="png", show_default=True)
@click.option("--overwrite", is_flag=True, help="replace figures that already exist in DIR")
@reports_errors()
def plot(out, err, result, baseline, out_dir, fmt, overwrite):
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
    from aerokit.presentation import plots

    if result.suffix.lower() == ".csv":  # a sweep index: lap time against each swept value
        from aerokit.core.results.sweep_index import read_index

        out_dir = out_dir or Path("figures") / result.parent.name
        paths = plots.save_sweep_figures(read_index(result), out_dir, fmt=fmt, overwrite=overwrite)
        for p in paths:
            out.print(f"wrote [bold]{escape(str(p))}[/]")
        return
    res = _read_all([result])[0][1]
    base = _read_all([baseline])[0][1] if baseline else None
    out_dir = out_dir or Path("figures") / result.stem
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


@click.command(context_settings=CONTEXT)
@click.argument("results", nargs=-1, required=True, type=click.Path(path_type=Path, dir_okay=False),
                metavar="RESULT.h5...")
@click.option("--baseline", type=click.Path(path_type=Path, dir_okay=False), metavar="B.h5",
              help="the reference of every difference (default: the first of several results)")
@click.option("-o", "--output", type=click.Path(path_type=Path, dir_okay=False), required=True,
              metavar="REPORT.html", help="the report file")
@click.option("--overwrite", is_flag=True, help="replace REPORT.html if it exists")
@click.option("--title", help="the report's title")
@reports_errors()
def report(out, err, results, baseline, output, overwrite, title):
    """Write one self-contained, interactive HTML report of RESULT.h5... (opens offline).

    Lap and sector times and the optimised setup (Tables 6 and 7 of the study), the design
    parameters with their lap-time sensitivities, the physics checks, the GG envelope, the corner
    table with the time gained per corner and corner class, solver figures, the resolved
    configurations and the figures, interactive, for any number of runs, each in a colour of
    its own: a stack of traces of the channels picked from every channel the results hold,
    zooming and panning together (each y axis fits what is shown), a read-out of every run's
    values at the cursor, the track map coloured by any channel (Δtime and Δspeed among them)
    and one tick box per run to show or hide it. Differences are run minus --baseline (else the
    first result): negative is faster. Needs the optional Bokeh: pip install 'aerokit[report]'.

    \b
    Example:
      aerokit report results/c2.h5 results/c3.h5 results/c4.h5 --baseline results/c1.h5 -o study.html
      aerokit report results/sweep-quickstart-wing-brake/index.csv -o sweep.html   # every solved point
    """
    from aerokit.presentation.html_report import build_report, write_report

    refuse_existing(output, overwrite)
    runs = _read_all(_expand_indexes(results))
    base = _read_all([baseline])[0] if baseline else None
    seen: dict[str, int] = {}
    for i, (name, r) in enumerate([*([base] if base else []), *runs]):  # one name per run: c1, c1 (2), ...
        seen[name] = seen.get(name, 0) + 1
        if seen[name] > 1:
            label = f"{name} ({seen[name]})"
            if base and i == 0:
                base = (label, r)
            else:
                runs[i - bool(base)] = (label, r)
    try:
        html = build_report(runs, base, title=title)
    except ValueError as exc:  # e.g. results on different tracks
        raise click.UsageError(str(exc)) from None
    write_report(html, output, overwrite=overwrite)
    out.print(f"report written to [bold]{escape(str(output))}[/] ({len(html) / 1e6:.1f} MB)")


@click.command(context_settings=CONTEXT, short_help="Write a result as a CSV or Parquet table.")
@click.argument("result", type=click.Path(path_type=Path, dir_okay=False), metavar="RESULT.h5")
@click.option("--format", "fmt", type=click.Choice(["csv", "parquet"]), default="csv", show_default=True)
@click.option("-o", "--output", type=click.Path(path_type=Path, dir_okay=False), metavar="OUT",
              help="the table file (default: RESULT with the format's suffix, beside it)")
@click.option("--angles", type=click.Choice(["rad", "deg"]), default="rad", show_default=True,
              help="the one unit of every angle (and angular rate) in the table")
@click.option("--overwrite", is_flag=True, help="replace OUT (and its units file) if it exists")
@reports_errors()
def export(out, err, result, fmt, output, angles, overwrite):
    """Write RESULT.h5 as one table over distance, for tools that do not read HDF5.

    One row per collocation point: s (m), the time t, speed, the racing line's x and y, the
    curvatures of the centre line and of the car's path, the accelerations in g, then every
    state, control, algebraic and output of the trajectory; every angle in --angles, a
    dimensionless unit written 1. CSV: a row of names, then the values (pandas:
    read_csv(path, index_col="s")); the units, long names and the run's headline values are in
    OUT's sidecar NAME.units.json, written with it. Parquet: s is the index, each column keeps its
    units and long_name in its field metadata and the run's headline values in the file's
    (pandas.read_parquet gives them back as df.attrs). Needs pandas, and pyarrow for Parquet:
    pip install 'aerokit[export]'.

    \b
    Examples:
      aerokit export results/quickstart.h5                      # results/quickstart.csv, .units.json
      aerokit export results/c1.h5 --format parquet -o c1.parquet
    """
    from aerokit.core.results.export import units_path, write_table

    output = output or result.with_suffix(f".{fmt}")
    refuse_existing(output, overwrite)
    if fmt == "csv":
        refuse_existing(units_path(output), overwrite)
    res = _read_all([result])[0][1]
    write_table(res, output, fmt, overwrite=overwrite, angles=angles)
    side = f", units in [bold]{escape(str(units_path(output)))}[/]" if fmt == "csv" else ""
    out.print(f"wrote [bold]{escape(str(output))}[/] ({len(res.s)} rows, angles in {angles}){side}")
