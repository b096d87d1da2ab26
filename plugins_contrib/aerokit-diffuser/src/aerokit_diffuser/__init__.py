"""aerokit-diffuser: an active underbody diffuser, with an optional static mode."""

from aerokit import hookimpl

from .device import Diffuser, DiffuserConfig

__all__ = ["Diffuser", "DiffuserConfig"]
__version__ = "0.1.0"
AEROKIT_PLUGIN_API = 1


@hookimpl
def aerokit_register_devices(registry):
    """Register the ``underbody_diffuser`` device."""
    registry.add_device("underbody_diffuser", Diffuser)
