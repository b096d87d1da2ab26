"""aerokit: minimum-lap-time optimisation of cars with active aerodynamics.

Public API for plugin authors and scripts: the component interfaces, the variable and
constraint records, aero coefficients and maps, and the ``hookimpl`` marker.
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


__all__ = [
    "COMPONENTS", "PLUGIN_API_VERSION", "WHEELS", "AeroCoefficients", "AerokitError", "BuildContext", "CentrelineTrack",
    "ConfigError",
    "Constraint", "Device", "MapElement", "Output", "ParamSpec", "PluginError", "PointState", "PolynomialAeroMap",
    "Powertrain", "ResultFileError", "SolveFailed", "Track", "TrackError", "TrackInfo", "TrackSource", "Tyre",
    "VarSpec", "__version__", "hookimpl", "polynomial", "read_result",
]
