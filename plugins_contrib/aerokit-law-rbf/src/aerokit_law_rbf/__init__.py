"""aerokit-law-rbf: a control-law family of normalised Gaussian radial basis functions."""

from aerokit import hookimpl

from .law import DEFAULT_RANGES, RBFConfig, RBFLaw, rbf_basis

__all__ = ["DEFAULT_RANGES", "RBFConfig", "RBFLaw", "rbf_basis"]
__version__ = "0.1.0"
AEROKIT_PLUGIN_API = 3  # control-law families (ControlLaw)


@hookimpl
def aerokit_register_laws(registry):
    """Register the ``rbf`` law family."""
    registry.add_law("rbf", RBFLaw)
