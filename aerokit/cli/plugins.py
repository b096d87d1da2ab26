"""``aerokit plugins`` (and ``plugins new``) and ``aerokit tracks``: what is installed."""

from __future__ import annotations

import json
from pathlib import Path

import click

from aerokit.presentation.safetext import escape
from aerokit.scaffold import KINDS

from .common import CONTEXT, consoles, disable_plugin_option, load_plugins, reports_errors


class _PluginsGroup(click.Group):
    """``aerokit plugins NAME``: a first argument that is not a sub-command names a plugin to show."""

    def resolve_command(self, ctx, args):
        if args and args[0] not in self.commands and not args[0].startswith("-"):
            return "options", self.commands["options"], args
        return super().resolve_command(ctx, args)


@click.group(cls=_PluginsGroup, context_settings=CONTEXT, invoke_without_command=True,
             subcommand_metavar="[NAME | new KIND NAME]")
@click.option("--json", "as_json", is_flag=True, help="print as JSON")
@disable_plugin_option
@click.pass_context
@reports_errors()
def plugins(out, err, ctx, as_json, disabled):
    """List installed plugins: the components they register (kind, name, distribution, version),
    the hooks each plugin implements, and any plugin that failed to load.

    \b
    aerokit plugins NAME               the configuration keys of a plugin or component: key, type,
                                       default, range, unit and description (--json too)
    aerokit plugins new KIND NAME      write the skeleton of a new plugin package
                                       (KIND: device, tyre, powertrain or track)
    """
    if ctx.invoked_subcommand is not None:
        return
    from aerokit.presentation.listings import plugin_data

    ps = load_plugins(disabled, err, quiet=as_json)
    if as_json:
        click.echo(json.dumps(plugin_data(ps), indent=2))
        return
    from aerokit.presentation.console import plugin_table

    out.print(plugin_table(ps, expand=out.is_terminal))


@plugins.command("options", context_settings=CONTEXT, hidden=True)
@click.argument("name")
@click.option("--json", "as_json", is_flag=True, help="print as JSON")
@disable_plugin_option
@click.pass_context
@reports_errors()
def plugin_options(out, err, ctx, name, as_json, disabled):
    """The configuration keys of plugin or component NAME: key, type, default, range, unit and description."""
    from aerokit.presentation.listings import plugin_options_data, plugin_options_view

    parent = ctx.parent.params if ctx.parent is not None else {}
    as_json = as_json or parent.get("as_json", False)
    ps = load_plugins(tuple(parent.get("disabled", ())) + tuple(disabled), err, quiet=as_json)
    data = plugin_options_data(ps, name)
    if as_json:
        click.echo(json.dumps(data if len(data) > 1 else data[0], indent=2))
        return
    for part in plugin_options_view(data, expand=out.is_terminal):
        out.print(part)


@plugins.command("new", context_settings=CONTEXT)
@click.argument("kind", type=click.Choice(list(KINDS)))
@click.argument("name")
@click.option("-d", "--directory", type=click.Path(file_okay=False, path_type=Path), default=Path("."),
              show_default=True, help="folder in which the package folder aerokit-NAME is created")
@click.option("--summary", metavar="TEXT",
              help="one-line description: the component's summary, the package's description and its README's "
                   "first line (default: a placeholder to edit in those three places)")
@click.option("--state", is_flag=True,
              help="(device) with a state of its own: an actuator temperature, its rate and a lap summary")
def plugins_new(kind, name, directory, summary, state):
    """Write a plugin package skeleton: pyproject with an `aerokit` entry point, the component
    (a device, tyre, powertrain or track source), contract tests (aerokit.testing) and a README.

    \b
    Example:
      aerokit plugins new device gurney_flap --summary "a Gurney flap on the rear wing" --state
      pip install -e ./aerokit-gurney-flap && pytest aerokit-gurney-flap/tests
    """
    from aerokit.core.contract.errors import AerokitError
    from aerokit.scaffold import new_plugin

    out, _ = consoles()
    try:
        files = new_plugin(kind, name, directory, summary=summary, state=state)
    except AerokitError as exc:  # a bad name or an existing folder: a usage error of this command
        raise click.UsageError(str(exc)) from None
    root = files[0].parent
    for f in files:
        out.print(f"wrote {escape(str(f))}")
    out.print(f"next: pip install -e {escape(str(root))} && pytest {escape(str(root / 'tests'))}")


@click.command(context_settings=CONTEXT)
@click.option("--json", "as_json", is_flag=True, help="print as JSON")
@disable_plugin_option
@reports_errors()
def tracks(out, err, as_json, disabled):
    """List the tracks aerokit can open by name (search path and generated circuits)."""
    from aerokit.core.host.tracks import TRACK_PATH_ENV, search_path
    from aerokit.presentation.listings import tracks_table
    from aerokit.presentation.render import json_rows, to_rich

    ps = load_plugins(disabled, err, quiet=as_json)
    paths = search_path()
    infos = [i for e in ps.registry.entries("track") for i in e.obj.available(paths)]
    listing = tracks_table(infos)
    if as_json:
        click.echo(json.dumps({"search_path": [str(p) for p in paths], "tracks": json_rows(listing)}, indent=2))
        return
    out.print(to_rich(listing, title_justify="center"))
    out.print(f"search path (${TRACK_PATH_ENV}, then the user folder): " + ", ".join(escape(str(p)) for p in paths))
