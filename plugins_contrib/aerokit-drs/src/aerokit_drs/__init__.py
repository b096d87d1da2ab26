"""aerokit-drs: a rear-wing flap (DRS) that may open only inside named zones of the track."""

from aerokit import hookimpl

from .device import DRSFlap, DRSFlapConfig

__all__ = ["DRSFlap", "DRSFlapConfig"]
__version__ = "0.1.0"
AEROKIT_PLUGIN_API = 1


@hookimpl
def aerokit_register_devices(registry):
    """Register the ``drs_flap`` device."""
    registry.add_device("drs_flap", DRSFlap)
