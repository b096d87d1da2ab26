"""aerokit-hot-actuator: an active rear wing whose actuator heats as it moves and, when hot,
moves more slowly (a device with two states: the wing's angle and the actuator's temperature)."""

from aerokit import hookimpl

from .wing import HotRearWing, HotRearWingConfig

__all__ = ["HotRearWing", "HotRearWingConfig"]
__version__ = "0.1.0"
AEROKIT_PLUGIN_API = 2  # component states, integrated outputs and lap summaries


@hookimpl
def aerokit_register_devices(registry):
    """Register the ``hot_rear_wing`` device."""
    registry.add_device("hot_rear_wing", HotRearWing)
