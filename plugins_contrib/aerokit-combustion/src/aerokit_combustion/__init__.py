"""aerokit-combustion: a rear-drive combustion engine with a torque curve."""

from aerokit import hookimpl

from .powertrain import RearCombustion, RearCombustionConfig, torque_curve

__all__ = ["RearCombustion", "RearCombustionConfig", "torque_curve"]
__version__ = "0.1.0"
AEROKIT_PLUGIN_API = 1


@hookimpl
def aerokit_register_powertrains(registry):
    """Register the ``rear_combustion`` powertrain."""
    registry.add_powertrain("rear_combustion", RearCombustion)
