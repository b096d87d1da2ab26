"""``aerokit aero fit``: Eq. (25) polynomials fitted to CFD samples."""

from __future__ import annotations

import json
from pathlib import Path

import click

from aerokit.presentation.safetext import escape

from .common import CONTEXT, reports_errors


@click.group(context_settings=CONTEXT, short_help="Aero maps: fit the Eq. (25) polynomials to CFD samples.")
def aero():
    """Aero maps: fit Eq. (25) polynomials to CFD samples."""


@aero.command("fit", context_settings=CONTEXT)
@click.argument("samples", type=click.Path(path_type=Path, dir_okay=False, exists=True), metavar="SAMPLES.csv")
@click.option("--order", type=click.IntRange(1, 9), default=2, show_default=True, help="polynomial order N")
@click.option("--element", default="NEW", show_default=True, help="element name in the map")
@click.option("-o", "--output", type=click.Path(path_type=Path, dir_okay=False), metavar="MAP.toml",
              help="write the element as TOML (to add to an aero-map file)")
@click.option("--json", "as_json", is_flag=True, help="print the fit as JSON")
@reports_errors()
def aero_fit(out, err, samples, order, element, output, as_json):
    """Least-squares fit of each force component's increment over the angle (no constant term).

    SAMPLES.csv has a header 'angle' (deg) and columns among CL_front, CL_rear, CL_left,
    CL_right, CD, CS_front, CS_rear, each the increment at that angle. Prints the coefficients
    P(1..N) and the fit residuals; -o writes an [elements.NAME] table for an aero-map file.
    """
    from aerokit.core.config.aerofit import element_toml, fit, read_samples
    from aerokit.core.results.atomic import write_text
    from aerokit.presentation.listings import fit_table
    from aerokit.presentation.render import json_rows, to_rich

    angle, values = read_samples(samples)
    fits = fit(angle, values, order)
    text = element_toml(element, angle, fits)
    listing = fit_table(fits, title=f"fit of {samples.name}: order {order}, {angle.size} samples")
    if as_json:
        click.echo(json.dumps({"element": element, "range": [float(angle.min()), float(angle.max())],
                               "fits": json_rows(listing)}, indent=2))
    else:
        out.print(to_rich(listing, title_justify="center"))
        out.print(escape(text))
    if output:
        if output.exists():
            raise click.UsageError(f"{output} already exists")
        write_text(output, text)
