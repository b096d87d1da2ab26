"""aerokit: minimum-lap-time optimisation of cars with active aerodynamics.

Public API for scripts and notebooks: :func:`solve`, :func:`load_config`, :class:`Session`,
:func:`read_result` and the :class:`Result` they return, :func:`report` and :func:`compare`
(docs/python-api.md); for plugin
authors (docs/plugins.md): the component interfaces, the variable and constraint records, aero
coefficients and maps, the formulas plugins share, a BuildContext outside a run, and the
``hookimpl`` marker.
"""

from aerokit.core.contract.api import PLUGIN_API_VERSION, __version__, hookimpl
from aerokit.core.contract.aero import COMPONENTS, AeroCoefficients, MapElement, PolynomialAeroMap, polynomial
from aerokit.core.contract.errors import AerokitError, ConfigError, PluginError, ResultFileError, SolveFailed, TrackError
from aerokit.core.contract.formulas import magic_formula, magic_formula_angle, magic_formula_peak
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
from aerokit.core.contract.laws import SIGNALS, Coefficient, ControlLaw, is_signal, signal_names
from aerokit.core.contract.track import CentrelineTrack, RibbonTrack
from aerokit.core.contract.variables import Constraint, Output, ParamSpec, StateSpec, Summary, VarSpec


def read_result(path):
    """Read a result file written by ``aerokit run`` (see docs/results-format.md): a ``Result``
    (``laptime``, ``parameters``, ``result["vx"]`` for any trajectory, ``summary()``; docs/analysis.md)."""
    from aerokit.core.results.hdf5 import read_result as _read

    return _read(path)


#: the solving API, imported on first use (a plugin importing aerokit does not load the solver)
_LAZY = {"solve": "aerokit.session", "load_config": "aerokit.session", "Session": "aerokit.session",
         "default_session": "aerokit.session", "RunConfig": "aerokit.core.config.load",
         "Result": "aerokit.core.results.record", "report": "aerokit.notebook", "compare": "aerokit.notebook",
         "Comparison": "aerokit.notebook"}


def __getattr__(name):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'aerokit' has no attribute {name!r}")


def __dir__():
    """The module's names and the lazy ones (``dir(aerokit)`` lists ``solve``, ``report``, ...), importing nothing."""
    return sorted(set(globals()) | set(_LAZY))


def build_context(car=None, *, vehicle=None, **kw) -> BuildContext:
    """The BuildContext a run of ``car`` (a car or run configuration file; default: the study's car,
    shipped with aerokit) gives its components; ``vehicle`` changes keys of its ``[vehicle]`` table,
    ``aero_map`` (a file, a PolynomialAeroMap or None) replaces its map, ``base_dir`` the folder
    relative paths are read from. Raises ConfigError for a car or key that is not valid."""
    from aerokit.core.config.context import build_context as _build

    return _build(car, vehicle=vehicle, **kw)


__all__ = [
    "COMPONENTS", "PLUGIN_API_VERSION", "WHEELS", "AeroCoefficients", "AerokitError", "BuildContext", "CentrelineTrack",
    "ConfigError",
    "Coefficient", "Constraint", "ControlLaw", "Device", "SIGNALS", "MapElement", "is_signal", "signal_names", "Output", "ParamSpec", "PluginError", "PointState", "PolynomialAeroMap",
    "Powertrain", "ResultFileError", "RibbonTrack", "SolveFailed", "Track", "TrackError", "TrackInfo", "TrackSource",
    "Tyre",
    "StateSpec", "Summary", "VarSpec", "__version__", "build_context", "hookimpl", "magic_formula", "magic_formula_angle", "magic_formula_peak", "polynomial",
    "read_result", "solve", "load_config", "Session", "default_session", "RunConfig", "Result", "report", "compare",
    "Comparison",
]
