"""What identifies this aerokit to its plugins and in its result files: the hook-implementation
marker, the version of the plugin interface and the package version."""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

import pluggy

#: Marker for hook implementations in plugins: ``@aerokit.hookimpl``.
hookimpl = pluggy.HookimplMarker("aerokit")

#: Version of the plugin interface; a plugin may declare ``AEROKIT_PLUGIN_API`` to be checked.
PLUGIN_API_VERSION = 1

try:
    __version__ = version("aerokit")
except PackageNotFoundError:  # pragma: no cover - running from a checkout that was never installed
    __version__ = "0.0.0+unknown"
