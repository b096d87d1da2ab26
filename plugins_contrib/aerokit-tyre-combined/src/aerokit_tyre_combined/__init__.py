"""aerokit-tyre-combined: Pacejka '96 curves combined by the similarity method."""

from aerokit import hookimpl

from .tyre import PacejkaCombined, PacejkaCombinedConfig

__all__ = ["PacejkaCombined", "PacejkaCombinedConfig"]
__version__ = "0.1.0"
AEROKIT_PLUGIN_API = 1


@hookimpl
def aerokit_register_tyres(registry):
    """Register the ``pacejka_combined`` tyre."""
    registry.add_tyre("pacejka_combined", PacejkaCombined)
