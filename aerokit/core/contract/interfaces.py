"""The abstract interfaces a plugin implements: Device, Tyre, Powertrain, Track and TrackSource.

Every component is built by the core as ``Cls(name=..., config=..., context=...)``, where
``config`` is an instance of the class's own attrs ``Config`` (validated from the run's TOML) and
``context`` a :class:`BuildContext`. Methods that receive symbolic arguments get CasADi
expressions and must return CasADi expressions built only from them (plus numbers): they are
called once per model build, never per grid point. Units are SI unless a VarSpec says
otherwise; the vehicle frame is x forward, y left, z up; yaw is positive anticlockwise.
"""

from __future__ import annotations

import abc
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar

import attrs
import numpy as np

from .aero import AeroCoefficients, PolynomialAeroMap
from .variables import Constraint, Output, ParamSpec, StateSpec, Summary, VarSpec

if TYPE_CHECKING:  # pragma: no cover
    from ..config.vehicle import VehicleConfig

#: Wheel order used everywhere: front-left, front-right, rear-left, rear-right.
WHEELS = ("fl", "fr", "rl", "rr")


@attrs.frozen(kw_only=True)
class BuildContext:
    """What a component may know about the rest of the run when it is built: the chassis
    (``vehicle``, the run's ``[vehicle]`` table), the run's aero map (``[aero] map``, or None)
    and the folder of the run's configuration (``base_dir``). ``aerokit.build_context()`` makes one
    outside a run."""

    vehicle: "VehicleConfig"
    aero_map: "PolynomialAeroMap | None" = None
    base_dir: Path = Path(".")

    def aero_map_for(self, path: str | Path | None = None) -> PolynomialAeroMap:
        """The aero map of file ``path`` (relative to ``base_dir``), or the run's when None.

        :raises ValueError: there is none (a run without ``[aero] map`` and no ``path``).
        """
        if path is not None:
            return PolynomialAeroMap.load(self.base_dir / path)
        if self.aero_map is None:
            raise ValueError("no aero map: set [aero] map in the run or map in this device")
        return self.aero_map


@attrs.frozen(kw_only=True)
class PointState:
    """Quantities at one collocation point that devices may use in constraints or outputs.

    All are CasADi expressions except ``s`` and ``kappa`` which are too (numeric data inputs).
    """

    s: Any            # distance along the centre line (m)
    kappa: Any        # centre-line curvature (1/m)
    vx: Any           # longitudinal speed (m/s)
    vy: Any           # lateral speed (m/s)
    yaw_rate: Any     # r (rad/s)
    ax: Any           # longitudinal acceleration (m/s^2), tyre + aero + rolling forces / m
    ay: Any           # lateral acceleration (m/s^2)
    steer: Any = None  # front road-wheel steering angle delta (rad)
    drive: Any = None  # drive demand (1 at full drive torque), from Powertrain.demands; None: not given
    brake: Any = None  # brake demand (1 at full brake torque), from Powertrain.demands; None: not given
    wheel_torques: Any = None  # (fl, fr, rl, rr) torque at each wheel (N m), powertrain's and systems' together
    wheel_speeds: Any = None  # (fl, fr, rl, rr) wheel speeds omega (rad/s)


#: what a device may set on the chassis besides its aero coefficients (Device.chassis_inputs):
#: name -> (unit, meaning). Each is absent (the planar model of the paper) unless a device sets it.
CHASSIS_INPUTS: dict[str, tuple[str, str]] = {
    "rear_steer": ("rad", "steering angle of both rear road wheels (positive as the front's: to the left); "
                          "summed over devices"),
    "wheel_torque_offsets": ("N m", "four torques (fl, fr, rl, rr) added to the powertrain's at the wheels "
                                    "(torque vectoring); summed over devices"),
    "roll_stiffness_split": ("-", "fraction of roll stiffness at the rear axle, in place of the design parameter "
                                  "(Eqs. 22-24); one device at most"),
}
#: the prefix of a powertrain design parameter a device may set in its place (e.g.
#: ``"powertrain.brake_balance"``: an active brake balance); one device at most per parameter
POWERTRAIN_PREFIX = "powertrain."


class Component(abc.ABC):
    """Common behaviour: a named instance built from a validated attrs ``Config``."""

    #: attrs class (frozen, kw_only) validated from the component's TOML table
    Config: ClassVar[type]
    #: one-line description shown by ``aerokit plugins``
    summary: ClassVar[str] = ""

    def __init__(self, *, name: str, config: Any, context: BuildContext):
        self.name = name
        self.config = config
        self.context = context

    def controls(self) -> Sequence[VarSpec]:
        """Controls this component adds (local names; the core prefixes device controls)."""
        return ()

    def parameters(self) -> Sequence[ParamSpec]:
        """Design parameters this component adds, fixed or optimised."""
        return ()

    def states(self) -> Sequence[StateSpec]:
        """States this component adds (local names; the core prefixes device states), each with its
        closure over the lap. Their time derivatives come from ``state_rates``. Default: none."""
        return ()

    def summaries(self) -> Sequence[Summary]:
        """Figures of the lap this component's users should see (:class:`~aerokit.Summary`), each
        of one of its outputs or states. A channel no summary names still gets its default: an
        output declared ``integrate`` its net integral over the lap, a state its start, end,
        least and largest value. Default: none beyond those."""
        return ()


class Device(Component):
    """A device on the car with controls or settings of its own: an aerodynamic device changes the
    force coefficients of Eq. (26); an active chassis system (brake balance, torque distribution,
    torque vectoring, roll-stiffness split, rear steer) sets chassis inputs
    (:meth:`chassis_inputs`) and returns no coefficient increments."""

    @abc.abstractmethod
    def aero(self, values: Mapping[str, Any]) -> AeroCoefficients:
        """Coefficient increments (Eq. 25) for this device.

        :param values: the device's controls and parameters by local name (CasADi expressions,
            in the units their specs declare).
        :returns: increments for each of the seven components; side forces positive to the left.
        """

    def elements(self) -> Sequence[str]:
        """Names of the aero-map elements whose increments :meth:`aero` contains.

        One element, one device: a run in which two devices (or one device twice) name the same
        element is refused, since Eq. (26) would count its increments twice. Default: none (a
        device whose aero law is its own, not read from a map).
        """
        return ()

    def force_height(self) -> float:
        """Height (m) at which this device's drag and side force act (load transfer, Eqs. 20-21).

        Default: the Config's ``height`` when it has one that is set (``aerokit.config.height_field``),
        else the vehicle's rear-wing height ``h_rw``.
        """
        height = getattr(self.config, "height", None)
        return self.context.vehicle.h_rw if height is None else float(height)

    def chassis_inputs(self, values: Mapping[str, Any]) -> Mapping[str, Any]:
        """What this device sets on the chassis, by name: one of :data:`CHASSIS_INPUTS`
        (``rear_steer``, ``wheel_torque_offsets``, ``roll_stiffness_split``) or
        ``"powertrain.<parameter>"``, a design parameter of the powertrain driven by this device
        (``"powertrain.brake_balance"``), each a CasADi expression of the device's values (four
        of them for ``wheel_torque_offsets``). A parameter set by a device is no longer optimised.
        Default: none (an aero device)."""
        return {}

    def constraints(self, values: Mapping[str, Any], point: PointState) -> Sequence[Constraint]:
        """Extra path constraints (e.g. an activation rule, a motor's limit). Default: none."""
        return ()

    def outputs(self, values: Mapping[str, Any], point: PointState) -> Sequence[Output]:
        """Extra named quantities to record. Default: none."""
        return ()

    def state_rates(self, values: Mapping[str, Any], point: PointState) -> Mapping[str, Any]:
        """d(state)/dt of each of :meth:`states` by local name (``values`` holds the states too)."""
        return {}


class Tyre(Component):
    """A tyre model giving forces from slips and vertical load, and its grip limit."""

    @abc.abstractmethod
    def forces(self, slip_ratio: Any, slip_angle: Any, fz: Any) -> tuple[Any, Any]:
        """Longitudinal and lateral force (N) from slip ratio (-), slip angle (rad) and load (N)."""

    @abc.abstractmethod
    def friction(self, fz: Any) -> Any:
        """Friction coefficient at load ``fz`` (N), used by the grip limit."""

    def grip_constraints(self, fx: Any, fy: Any, fz: Any) -> Sequence[Constraint]:
        """Grip limit; default is the friction circle of Eq. (40), written without division.

        (Fx^2 + Fy^2 - (mu Fz)^2) / Fz0^2 <= 0 is Eq. (40) multiplied by Fz^2/Fz0^2: the same set
        for Fz > 0, without the ill-conditioning of dividing by Fz^2.
        """
        mu = self.friction(fz)
        return (Constraint(name="grip", expr=(fx ** 2 + fy ** 2 - (mu * fz) ** 2), upper=0.0,
                           scale=self.nominal_load() ** 2),)

    def slip_constraints(self, slip_ratio: Any, slip_angle: Any, fz: Any) -> Sequence[Constraint]:
        """Limits on the slips themselves (e.g. staying below the peak of the force curve). Default: none."""
        return ()

    def nominal_load(self) -> float:
        """A typical vertical load (N) used to scale the tyre's constraints."""
        return 5000.0

    def load_range(self) -> tuple[float, float]:
        """Vertical loads (N) over which the model is valid: (lowest, highest). Numeric.

        A car whose static wheel loads lie outside is refused before the solve, and a solution
        whose loads leave it is reported as not valid. Default: any positive load (the
        friction coefficient is checked on its own, before and after the solve).
        """
        return 0.0, math.inf

    def peak_slip(self) -> tuple[float, float]:
        """Slip ratio and slip angle (rad) at which the pure-slip forces peak (for initial guesses)."""
        return 0.15, 0.15


class Powertrain(Component):
    """Drive and brake torques at the four wheels, with their limits."""

    @abc.abstractmethod
    def wheel_torques(self, values: Mapping[str, Any]) -> tuple[Any, Any, Any, Any]:
        """Torques (N m) at fl, fr, rl, rr from the powertrain's controls and parameters."""

    def constraints(self, values: Mapping[str, Any], wheel_speeds: Sequence[Any]) -> Sequence[Constraint]:
        """Limits such as power and motor speed; ``wheel_speeds`` in rad/s, order fl, fr, rl, rr."""
        return ()

    def outputs(self, values: Mapping[str, Any], wheel_speeds: Sequence[Any]) -> Sequence[Output]:
        return ()

    def state_rates(self, values: Mapping[str, Any], wheel_speeds: Sequence[Any]) -> Mapping[str, Any]:
        """d(state)/dt (per second) of each of :meth:`states` by name; ``values`` holds the states
        too, ``wheel_speeds`` in rad/s. The core converts them to distance with S_f."""
        return {}

    def demands(self, values: Mapping[str, Any]) -> Mapping[str, Any]:
        """The driver's demands a car's controllers read, dimensionless: ``"drive"`` (1 at full
        drive torque, below 0 when the drive regenerates) and ``"brake"`` (0 off, 1 at full brake
        torque), as CasADi expressions of the controls and parameters. A control law reads them as
        the signals ``drive`` and ``brake``. Default: none (a law that reads them is refused)."""
        return {}

    @abc.abstractmethod
    def max_drive_torque(self, wheel_speed: np.ndarray, params: Mapping[str, float]) -> np.ndarray:
        """Largest total drive torque (N m, summed over wheels) at mean wheel speed ``wheel_speed`` (rad/s).

        Numeric (numpy): used for the quasi-steady initial guess. Zero beyond the speed limit.
        """

    @abc.abstractmethod
    def guess_controls(self, total_torque: np.ndarray, params: Mapping[str, float]) -> dict[str, np.ndarray]:
        """Controls that produce ``total_torque`` (N m, summed over wheels; < 0 is braking). Numeric."""


class Track(abc.ABC):
    """A closed circuit described along its centre line. Numeric (numpy) only."""

    name: str
    length: float
    #: sector boundaries as distances along the centre line (m), excluding 0 and the lap end
    sectors: tuple[float, ...] = ()
    #: where the track came from (file path or generator), for reports
    origin: str = ""

    @abc.abstractmethod
    def curvature(self, s: np.ndarray) -> np.ndarray:
        """Centre-line curvature (1/m) at distances ``s``; positive turning left."""

    @abc.abstractmethod
    def width_left(self, s: np.ndarray) -> np.ndarray:
        """Distance (m) from the centre line to the left edge."""

    @abc.abstractmethod
    def width_right(self, s: np.ndarray) -> np.ndarray:
        """Distance (m) from the centre line to the right edge."""

    @abc.abstractmethod
    def position(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Centre-line x, y (m)."""

    @abc.abstractmethod
    def heading(self, s: np.ndarray) -> np.ndarray:
        """Centre-line heading (rad from the x axis)."""

    # -- the road as a 3-D ribbon (docs/modelling-choices.md, "Three-dimensional roads") ----------
    # A flat road is the default: a track that overrides none of these is solved exactly as a
    # planar one. ``curvature`` stays the curvature the car sees in the road plane (the road
    # frame's rate about its own normal, Eq. 3D-1); ``s`` is the distance along the 3-D centre line.

    def is_flat(self) -> bool:
        """True if slope and banking are zero everywhere (then the model has no 3-D terms at all)."""
        return True

    def elevation(self, s: np.ndarray) -> np.ndarray:
        """Height (m) of the centre line above the track's datum, up positive."""
        return np.zeros(np.shape(s))

    def slope(self, s: np.ndarray) -> np.ndarray:
        """Road-frame pitch (rad): positive uphill in the direction of travel."""
        return np.zeros(np.shape(s))

    def banking(self, s: np.ndarray) -> np.ndarray:
        """Road-frame roll (rad): positive with the right edge lower than the left."""
        return np.zeros(np.shape(s))

    def slope_rate(self, s: np.ndarray) -> np.ndarray:
        """d(slope)/ds (rad/m); minus the vertical curvature of a crest on a road without banking."""
        return np.zeros(np.shape(s))

    def banking_rate(self, s: np.ndarray) -> np.ndarray:
        """d(banking)/ds (rad/m)."""
        return np.zeros(np.shape(s))


@attrs.frozen(kw_only=True)
class TrackInfo:
    """A track a source can open, as listed by ``aerokit tracks``."""

    name: str
    source: str
    location: str
    length: float | None = None


class TrackSource(abc.ABC):
    """Finds and opens tracks by name or path (e.g. CSV files on the search path, generated circuits)."""

    summary: ClassVar[str] = ""

    @abc.abstractmethod
    def available(self, search_path: Sequence[Path]) -> list[TrackInfo]:
        """Tracks this source can open."""

    @abc.abstractmethod
    def open(self, ref: str, search_path: Sequence[Path], *, smoothing: float) -> Track | None:
        """Open track ``ref`` (a name or a path), or return None if it is not this source's.

        A source that can repair bad input accepts a keyword ``repair: bool``; aerokit passes it
        only when the user asks (``--repair``) and reads what changed from ``track.repairs``.
        """

    def searched(self, ref: str, search_path: Sequence[Path]) -> list[str]:
        """Where this source looked for ``ref`` (for 'track not found' messages)."""
        return []
