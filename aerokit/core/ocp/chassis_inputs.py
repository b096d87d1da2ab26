"""The chassis inputs devices set (Device.chassis_inputs, docs/active-systems.md): each device's
checked and merged into what the vehicle model reads. Rear steer and wheel-torque offsets add up
over devices; a replaced design parameter (the roll-stiffness split, a powertrain parameter) has
one device at most. Without any, the model is the paper's, term for term."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from ..contract.interfaces import CHASSIS_INPUTS, POWERTRAIN_PREFIX, WHEELS

SUMMED = ("rear_steer", "wheel_torque_offsets")


def input_problems(name: str, inputs: Mapping[str, Any], powertrain_parameters: Sequence[str]) -> list[str]:
    """What is wrong with the keys and shapes of the chassis inputs device ``name`` sets."""
    out = []
    for key, value in inputs.items():
        if key.startswith(POWERTRAIN_PREFIX):
            if key[len(POWERTRAIN_PREFIX):] not in powertrain_parameters:
                out.append(f"device {name}: chassis_inputs() sets {key!r}, not a design parameter of the powertrain "
                           f"(its parameters: {', '.join(powertrain_parameters) or 'none'})")
        elif key not in CHASSIS_INPUTS:
            out.append(f"device {name}: chassis_inputs() sets {key!r}; a device may set "
                       f"{', '.join(CHASSIS_INPUTS)} or powertrain.<parameter>")
        elif key == "wheel_torque_offsets" and (not isinstance(value, (tuple, list)) or len(value) != len(WHEELS)):
            out.append(f"device {name}: chassis_inputs()['wheel_torque_offsets'] must be four torques "
                       f"({', '.join(WHEELS)})")
    return out


def clashes(keys_by_device: Mapping[str, Sequence[str]]) -> list[str]:
    """Replaced parameters set by more than one device."""
    owners: dict[str, list[str]] = {}
    for dev, keys in keys_by_device.items():
        for k in keys:
            if k not in SUMMED:
                owners.setdefault(k, []).append(dev)
    return [f"devices {', '.join(d)}: each sets {k}; one device at most may set it" for k, d in owners.items()
            if len(d) > 1]


def merged(per_device: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """The devices' chassis inputs together: rear steer and torque offsets summed, the rest as set."""
    out: dict[str, Any] = {}
    for inputs in per_device:
        for k, v in inputs.items():
            if k == "wheel_torque_offsets":
                v = tuple(v)
                out[k] = tuple(a + b for a, b in zip(out[k], v)) if k in out else v
            elif k == "rear_steer" and k in out:
                out[k] = out[k] + v
            else:
                out[k] = v
    return out
