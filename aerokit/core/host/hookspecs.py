"""Hook specifications of aerokit's plugin interface (pluggy project name ``aerokit``).

Plugins are found through the entry-point group ``aerokit``: each entry point names a module
(or object) holding ``@aerokit.hookimpl`` functions. aerokit's own built-ins are registered the
same way, from its own ``pyproject.toml``. Every registration hook receives a
:class:`~aerokit.core.host.registry.Registry` and adds named component classes to it; a name claimed
twice is an error that names both plugins.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import pluggy

if TYPE_CHECKING:  # pragma: no cover
    import click

    from .registry import Registry

hookspec = pluggy.HookspecMarker("aerokit")


@hookspec
def aerokit_register_devices(registry: "Registry") -> None:
    """Register aerodynamic device classes.

    Called once when the plugin manager is built.

    :param registry: call ``registry.add_device(name, cls)`` with a :class:`~aerokit.Device` subclass.

    .. versionadded:: 0.1
    """


@hookspec
def aerokit_register_tyres(registry: "Registry") -> None:
    """Register tyre model classes.

    :param registry: call ``registry.add_tyre(name, cls)`` with a :class:`~aerokit.Tyre` subclass.

    .. versionadded:: 0.1
    """


@hookspec
def aerokit_register_powertrains(registry: "Registry") -> None:
    """Register powertrain classes.

    :param registry: call ``registry.add_powertrain(name, cls)`` with a :class:`~aerokit.Powertrain` subclass.

    .. versionadded:: 0.1
    """


@hookspec
def aerokit_register_tracks(registry: "Registry") -> None:
    """Register track sources (things that find and open tracks by name or path).

    :param registry: call ``registry.add_track_source(name, source)`` with a
        :class:`~aerokit.TrackSource` instance.

    .. versionadded:: 0.1
    """


@hookspec
def aerokit_register_laws(registry: "Registry") -> None:
    """Register families of control laws (a device control commanded from measured signals).

    :param registry: call ``registry.add_law(name, cls)`` with a :class:`~aerokit.ControlLaw` subclass.

    .. versionadded:: 0.3
    """


@hookspec
def aerokit_add_commands(cli: "click.Group") -> None:
    """Add sub-commands to the ``aerokit`` command line.

    :param cli: the top-level click group; call ``cli.add_command(cmd)``.

    .. versionadded:: 0.1
    """
