"""``aerokit show``, ``compare``, ``plot`` and ``report``: what finished result files say."""

from __future__ import annotations

import json
from pathlib import Path

import click

from aerokit.presentation.safetext import escape

from .common import CONTEXT, refuse_existing, reports_errors


def _read_all(paths) -> list:
    """(label, Result) for each path; a missing or damaged file raises ResultFileError naming it."""
    from aerokit.core.results.hdf5 import read_result

    return [(p.stem, read_result(p)) for p in paths]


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
        out.print(summary(res, title=escape(str(result))))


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
    from aerokit.core.results.compare import comparison
    from aerokit.presentation.console import analysis_comparison, analysis_comparison_tables, comparison_tables

    runs = _read_all(results)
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
    configurations and the figures of `aerokit plot`, interactive: every trace over distance
    zooms and pans together, hovering reads the values and marks the place on the track map.
    Differences are run minus --baseline (else the first result): negative is faster. Needs
    the optional Bokeh: pip install 'aerokit[report]'.

    \b
    Example:
      aerokit report results/c2.h5 results/c3.h5 results/c4.h5 --baseline results/c1.h5 -o study.html
    """
    from aerokit.presentation.html_report import build_report, write_report

    refuse_existing(output, overwrite)
    runs = _read_all(results)
    base = _read_all([baseline])[0] if baseline else None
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
@click.option("--overwrite", is_flag=True, help="replace OUT if it exists")
@reports_errors()
def export(out, err, result, fmt, output, overwrite):
    """Write RESULT.h5 as one table over distance, for tools that do not read HDF5.

    One row per collocation point: s (m), the time t and every state, control, algebraic and
    output of the trajectory. CSV has a row of names, then a row of units, then the values
    (pandas: read_csv(path, skiprows=[1])); Parquet keeps each column's units and long_name in
    its field metadata and the run's headline values in the file's (pandas.read_parquet gives
    them back as df.attrs). Needs pandas, and pyarrow for Parquet: pip install 'aerokit[export]'.

    \b
    Examples:
      aerokit export results/quickstart.h5                      # results/quickstart.csv
      aerokit export results/c1.h5 --format parquet -o c1.parquet
    """
    from aerokit.core.results.export import write_table

    output = output or result.with_suffix(f".{fmt}")
    refuse_existing(output, overwrite)
    res = _read_all([result])[0][1]
    write_table(res, output, fmt, overwrite=overwrite)
    out.print(f"wrote [bold]{escape(str(output))}[/] ({len(res.s)} rows, {len(res.trajectory) + 2} columns)")
