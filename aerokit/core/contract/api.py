"""What identifies this aerokit to its plugins and in its result files: the hook-implementation
marker, the version of the plugin interface and the package version."""

from __future__ import annotations

import pluggy

from .distribution import own_distribution

#: Marker for hook implementations in plugins: ``@aerokit.hookimpl``.
hookimpl = pluggy.HookimplMarker("aerokit")

#: Version of the plugin interface. 1: aerokit 0.1 (devices, tyres, powertrains, track sources);
#: 2: aerokit 0.2, which adds component states (StateSpec, state_rates), integrated outputs and
#: lap summaries (Summary) and 3-D tracks, and keeps everything of 1; 3 adds control-law families
#: (ControlLaw), the driver's demands (Powertrain.demands), the chassis inputs of active systems
#: (Device.chassis_inputs) and PointState's steer, demands, wheel torques and wheel speeds, and
#: keeps everything of 2. A plugin module may declare ``AEROKIT_PLUGIN_API = n``, the version it
#: needs: it loads when n is one this aerokit provides.
PLUGIN_API_VERSION = 3
#: the versions of the interface this aerokit provides (a plugin written for any of them works)
PLUGIN_API_VERSIONS = (1, 2, 3)

_own = own_distribution()  # not the first distribution named aerokit on the path: the one imported
__version__ = _own.version if _own is not None else "0.0.0+unknown"  # a checkout never installed
