"""aerokit-brake-vectoring: brake-based torque vectoring, as road cars' ESC hydraulics do it: extra
friction brake torque on one wheel of an axle turns the car (it can only brake, and it costs energy)."""

from aerokit import hookimpl

from .device import BrakeVectoring, BrakeVectoringConfig

__all__ = ["BrakeVectoring", "BrakeVectoringConfig"]
__version__ = "0.1.0"
AEROKIT_PLUGIN_API = 3  # chassis inputs (wheel-torque offsets) and the point's wheel speeds


@hookimpl
def aerokit_register_devices(registry):
    """Register the ``brake_vectoring`` device."""
    registry.add_device("brake_vectoring", BrakeVectoring)
