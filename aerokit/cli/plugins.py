"""``aerokit plugins`` (and ``plugins new``) and ``aerokit tracks``: what is installed."""

from __future__ import annotations

import json
from pathlib import Path

import click

from aerokit.safetext import escape

from .common import CONTEXT, consoles, disable_plugin_option, load_plugins, reports_errors


@click.group(context_settings=CONTEXT, invoke_without_command=True)
@click.option("--json", "as_json", is_flag=True, help="print as JSON")
@disable_plugin_option
@click.pass_context
@reports_errors()
def plugins(out, err, ctx, as_json, disabled):
    """List installed plugins: the components they register (kind, name, distribution, version),
    the hooks each plugin implements, and any plugin that failed to load.

    \b
    aerokit plugins new device NAME    write the skeleton of a new plugin package
    """
    if ctx.invoked_subcommand is not None:
        return
    from aerokit.tables import plugin_data

    ps = load_plugins(disabled, err, quiet=as_json)
    if as_json:
        click.echo(json.dumps(plugin_data(ps), indent=2))
        return
    from aerokit.report import plugin_table

    out.print(plugin_table(ps))


@plugins.command("new", context_settings=CONTEXT)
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
    from aerokit.core.contract.errors import AerokitError
    from aerokit.scaffold import new_plugin

    out, _ = consoles()
    try:
        files = new_plugin(kind, name, directory)
    except AerokitError as exc:  # a bad name or an existing folder: a usage error of this command
        raise click.UsageError(str(exc)) from None
    root = files[0].parent
    for f in files:
        out.print(f"wrote {escape(str(f))}")
    out.print(f"next: pip install -e {escape(str(root))} && pytest {escape(str(root / 'tests'))}")


@click.command(context_settings=CONTEXT)
@click.option("--json", "as_json", is_flag=True, help="print as JSON")
@reports_errors()
def tracks(out, err, as_json):
    """List the tracks aerokit can open by name (search path and generated circuits)."""
    from aerokit.core.host.tracks import TRACK_PATH_ENV, search_path
    from aerokit.tables import tracks_view

    ps = load_plugins((), err, quiet=as_json)
    paths = search_path()
    infos = [i for e in ps.registry.entries("track") for i in e.obj.available(paths)]
    if as_json:
        click.echo(json.dumps({"search_path": [str(p) for p in paths],
                               "tracks": [{"name": i.name, "source": i.source, "location": i.location}
                                          for i in infos]}, indent=2))
        return
    out.print(tracks_view(infos))
    out.print(f"search path (${TRACK_PATH_ENV}, then the user folder): " + ", ".join(escape(str(p)) for p in paths))
