"""``aerokit law fit``: a control law fitted to a solved lap's device controls."""

from __future__ import annotations

import json
from pathlib import Path

import click

from aerokit.presentation.safetext import escape

from .common import CONTEXT, load_plugins, refuse_existing, reports_errors


@click.group(context_settings=CONTEXT,
             short_help="Control laws: fit one to a solved lap, show a run's (docs/control-laws.md).")
def law():
    """Control laws: a device's controls commanded from measured signals (docs/control-laws.md)."""


def _numbers(text: str, what: str) -> list[int]:
    try:
        return [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise click.BadParameter(f"{what}: give whole numbers separated by commas, e.g. 5,4 (got {text!r})") from None


@law.command("fit", context_settings=CONTEXT)
@click.argument("result", type=click.Path(path_type=Path, dir_okay=False), metavar="RESULT.h5")
@click.option("--device", required=True, help="the device whose controls the law commands, e.g. rear_wing")
@click.option("--form", default="table", show_default=True,
              help="the law family: table, linear, quadratic, constant (or a plugin's, `aerokit plugins`)")
@click.option("--inputs", default="vx", show_default=True, metavar="S1,S2",
              help="signals (vx, ax, ay, yaw_rate, steer, drive, brake, state.NAME); for linear, terms such as vx^2")
@click.option("--knots", default=None, metavar="N1,N2", help="table: weights per input (default 5 each)")
@click.option("--controls", default="", metavar="C1,C2", help="the device's controls to fit (default: all)")
@click.option("--fixed", is_flag=True, help="write the law as fixed (a tuned law to run elsewhere), not as a guess")
@click.option("-o", "--output", type=click.Path(path_type=Path, dir_okay=False), metavar="LAW.toml",
              help="write the law as a configuration fragment to extend a run with")
@click.option("--overwrite", is_flag=True, help="replace LAW.toml if it exists")
@click.option("--json", "as_json", is_flag=True, help="print the fit as JSON")
@reports_errors()
def law_fit(out, err, result, device, form, inputs, knots, controls, fixed, output, overwrite, as_json):
    """Fit a law of --form over --inputs to the controls of --device in RESULT.h5 (least squares
    over every point of the lap) and print its weights and error; -o writes it as a fragment
    that a run extends (devices merge by name), the weights as the initial guess of a
    closed-loop solve, or with --fixed as the law itself.

    \b
    Example:
      aerokit law fit results/c4.h5 --device rear_wing --inputs vx,ay --knots 5,4 -o rw-law.toml
      printf 'extends = ["configs/paper/c4.toml", "rw-law.toml"]\\n' > c4-law.toml && aerokit run c4-law.toml
    """
    from aerokit.core.results.atomic import write_text
    from aerokit.core.results.hdf5 import read_result
    from aerokit.core.studies.lawfit import fit_law

    if output is not None:
        refuse_existing(output, overwrite)
    names = [x.strip() for x in inputs.split(",") if x.strip()]
    table: dict = {} if form == "constant" else {"inputs": names}
    if form == "table":
        table["knots"] = _numbers(knots, "--knots") if knots else [5] * len(names)
    elif knots:
        raise click.UsageError("--knots: only a table law has knots")
    ps = load_plugins((), err, quiet=as_json)
    res = read_result(result)
    fit = fit_law(res, ps.registry, device, form, table, [c.strip() for c in controls.split(",") if c.strip()])
    text = fit.toml(fixed=fixed, origin=result.name)
    if as_json:
        click.echo(json.dumps({"device": fit.device, "form": fit.form, **fit.law_table, "weights": fit.weights,
                               "rms": fit.rms, "largest_error": fit.worst, "unit": fit.unit, "points": fit.points},
                              indent=2))
    else:
        for c in fit.weights:
            out.print(f"{escape(device)}.{escape(c)}: {fit.form} law, {len(fit.weights[c])} weights, error rms "
                      f"{fit.rms[c]:.4g} {escape(fit.unit[c])}, largest {fit.worst[c]:.4g} {escape(fit.unit[c])} "
                      f"over {fit.points} points")
        if output is None:
            click.echo(text)
    if output is not None:
        write_text(output, text, overwrite=overwrite)
        if not as_json:
            out.print(f"law written to [bold]{escape(str(output))}[/]")


@law.command("show", context_settings=CONTEXT)
@click.argument("result", type=click.Path(path_type=Path, dir_okay=False), metavar="RESULT.h5")
@click.option("--static", "static", type=click.Path(path_type=Path, dir_okay=False), metavar="C1.h5",
              help="the static car's lap (e.g. C1) on the same track and grid, for the share of the gain")
@click.option("--open-loop", "open_loop", type=click.Path(path_type=Path, dir_okay=False), metavar="OPEN.h5",
              help="the same devices as free schedules (no law) on the same track and grid")
@click.option("--json", "as_json", is_flag=True, help="print the laws (and the share) as JSON")
@reports_errors()
def law_show(out, err, result, static, open_loop, as_json):
    """Print the control laws of RESULT.h5: each commanded control, its family and inputs, its
    weights and how closely the control follows the law. With --static and --open-loop, also the
    share of the open-loop gain the law keeps: (static lap - law lap) / (static lap - open-loop lap).

    \b
    Example:
      aerokit law show results/c4-law.h5 --static results/c1.h5 --open-loop results/c4.h5
    """
    from aerokit.analysis.law_share import law_share
    from aerokit.core.results.hdf5 import read_result
    from aerokit.presentation import run_tables
    from aerokit.presentation.render import to_rich

    if (static is None) != (open_loop is None):
        raise click.UsageError("--static and --open-loop: give both (the share needs both laps) or neither")
    res = read_result(result)
    if not res.laws:
        raise click.UsageError(f"{result}: the run has no control law (a device's law table puts one on it)")
    share = None
    if static is not None:
        try:
            share = law_share(res, read_result(static), read_result(open_loop))
        except ValueError as exc:
            raise click.UsageError(f"{result}: {exc}") from None
    if as_json:
        click.echo(json.dumps({"laws": res.summary()["laws"], "share": share.as_dict() if share else None}, indent=2))
        return
    out.print(to_rich(run_tables.laws([("", res)])))
    if share is not None:
        out.print(to_rich(run_tables.law_shares([(result.name, share)])))
