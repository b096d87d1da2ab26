"""aerokit: minimum-lap-time optimisation of cars with active aerodynamics.

Public API for scripts and notebooks: :func:`solve`, :func:`load_config`, :class:`Session`,
:func:`read_result` and the :class:`Result` they return (docs/python-api.md); for plugin
authors: the component interfaces, the variable and constraint records, aero coefficients and
maps, and the ``hookimpl`` marker (docs/plugins.md).
"""

from aerokit.core.contract.api import PLUGIN_API_VERSION, __version__, hookimpl
from aerokit.core.contract.aero import COMPONENTS, AeroCoefficients, MapElement, PolynomialAeroMap, polynomial
from aerokit.core.contract.errors import AerokitError, ConfigError, PluginError, ResultFileError, SolveFailed, TrackError
from aerokit.core.contract.interfaces import (
    WHEELS,
    BuildContext,
    Device,
    PointState,
    Powertrain,
    Track,
    TrackInfo,
    TrackSource,
    Tyre,
)
from aerokit.core.contract.track import CentrelineTrack
from aerokit.core.contract.variables import Constraint, Output, ParamSpec, VarSpec


def read_result(path):
    """Read a result file written by ``aerokit run`` (see docs/results-format.md)."""
    from aerokit.core.results.hdf5 import read_result as _read

    return _read(path)


#: the solving API, imported on first use (a plugin importing aerokit does not load the solver)
_LAZY = {"solve": "aerokit.session", "load_config": "aerokit.session", "Session": "aerokit.session",
         "default_session": "aerokit.session", "RunConfig": "aerokit.core.config.load",
         "Result": "aerokit.core.results.record"}


def __getattr__(name):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'aerokit' has no attribute {name!r}")


__all__ = [
    "COMPONENTS", "PLUGIN_API_VERSION", "WHEELS", "AeroCoefficients", "AerokitError", "BuildContext", "CentrelineTrack",
    "ConfigError",
    "Constraint", "Device", "MapElement", "Output", "ParamSpec", "PluginError", "PointState", "PolynomialAeroMap",
    "Powertrain", "ResultFileError", "SolveFailed", "Track", "TrackError", "TrackInfo", "TrackSource", "Tyre",
    "VarSpec", "__version__", "hookimpl", "polynomial", "read_result",
    "solve", "load_config", "Session", "default_session", "RunConfig", "Result",
]
