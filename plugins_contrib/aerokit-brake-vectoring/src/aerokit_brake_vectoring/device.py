"""The brake-vectoring device: per vectored axle, two controls, the extra friction brake torque on
its left and on its right wheel (N m at the wheel, each >= 0), set on the chassis as
``wheel_torque_offsets`` that only ever subtract torque. Braking the left wheel turns the car to
the left.

Uses only aerokit's public API: ``aerokit.Device``, ``VarSpec``, ``Output`` and
``AeroCoefficients``, the chassis input ``wheel_torque_offsets`` (``Device.chassis_inputs``), the
wheel speeds of ``aerokit.PointState`` and the config helpers of ``aerokit.config``.

Two bounded controls, not one signed one through max(b, 0): the offsets are linear in the
controls, exactly zero at zero (held at zero, the device is the car without it), and the NLP stays
smooth. Braking both wheels of an axle at once only costs time and energy, so the optimum brakes
one of them.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import attrs

from aerokit import AeroCoefficients, Device, Output, Summary, VarSpec
from aerokit.config import field, gt, one_of, optional, weights3

#: the wheels (indices into fl, fr, rl, rr) of each axle: (left, right)
AXLES = {"front": (0, 1), "rear": (2, 3)}
#: J per kWh (the lap's energies are shown in kWh, as the powertrain's)
KWH = 3.6e6


@attrs.frozen(kw_only=True)
class BrakeVectoringConfig:
    axles: str = field(default="both", validator=one_of("both", "front", "rear"),
                       doc="the axles whose brakes vector the car: 'both', 'front' or 'rear'")
    max_torque: float = field(unit="N m", default=1500.0, validator=gt(0.0),
                              doc="largest extra brake torque on one wheel, at the wheel")
    rate_limit: float | None = field(unit="N m/s", default=2e4, validator=optional(gt(0.0)),
                                     doc="largest rate of change of a wheel's extra torque (the hydraulics' rate)")
    regularisation: tuple[float, ...] = field(default=(0.0, 0.0, 0.01), validator=weights3,
                                              doc="r0, r1, r2 on each control, per max_torque (Eq. 43)")


class BrakeVectoring(Device):
    """Extra friction brake torque on each wheel of the vectored axles (controls ``front_left``,
    ``front_right``, ``rear_left``, ``rear_right``; N m >= 0; the left wheel braked turns the car left)."""

    Config = BrakeVectoringConfig
    summary = "brake-based torque vectoring: extra friction brake torque on one wheel of an axle (ESC-style)"

    def _axles(self) -> list[str]:
        return list(AXLES) if self.config.axles == "both" else [self.config.axles]

    def controls(self) -> Sequence[VarSpec]:
        c = self.config
        return tuple(VarSpec(name=f"{a}_{side}", unit="N m", lower=0.0, upper=c.max_torque, scale=c.max_torque / 3,
                             initial=0.0, rate_limit=c.rate_limit, regularisation=c.regularisation,
                             reg_unit=c.max_torque, description=f"extra brake torque on the {a} {side} wheel")
                     for a in self._axles() for side in ("left", "right"))

    def offsets(self, values: Mapping[str, Any]) -> list[Any]:
        """The four wheel-torque offsets (fl, fr, rl, rr; N m), each <= 0."""
        out: list[Any] = [0.0] * 4
        for a in self._axles():
            left, right = AXLES[a]
            out[left], out[right] = -values[f"{a}_left"], -values[f"{a}_right"]
        return out

    def chassis_inputs(self, values):
        return {"wheel_torque_offsets": tuple(self.offsets(values))}

    def aero(self, values) -> AeroCoefficients:
        return AeroCoefficients()

    def force_height(self) -> float:
        return 0.0

    def outputs(self, values, point) -> Sequence[Output]:
        off = self.offsets(values)
        v = self.context.vehicle
        # right minus left, summed over the axles: the offsets' longitudinal forces T / r_w at half
        # the track either side of the centre line (anticlockwise +)
        yaw = sum(off[r] - off[l] for l, r in AXLES.values()) * 0.5 * v.track_width / v.wheel_radius
        out = [Output(name="yaw_moment", expr=yaw, unit="N m",
                      description="yaw moment of the extra brake torques through the tyres' longitudinal forces "
                                  "(anticlockwise +), (T_right - T_left) t / (2 r_w) at steady wheel speed")]
        if point.wheel_speeds is not None:
            wheels = [i for a in self._axles() for i in AXLES[a]]
            power = sum(-off[i] * point.wheel_speeds[i] for i in wheels)
            out.append(Output(name="brake_power", expr=power, unit="W", integrate=True,
                              description="power the extra braking dissipates: the sum of extra brake torque "
                                          "times wheel speed over the vectored wheels"))
        return out

    def summaries(self) -> Sequence[Summary]:
        return (Summary(name="brake_energy", channel="brake_power", take="net", unit="kWh", scale=1 / KWH,
                        label="brake vectoring", description="energy the extra braking dissipates over the lap"),)
