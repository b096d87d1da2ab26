"""Control laws: a device control commanded from signals the car can measure, instead of a free
function of the distance along the lap.

A law of family F gives the control u at a point as a weighted sum of basis functions of the
signals there, u = sum_i c_i b_i(signals); the weights c_i are design parameters of the run
(optimised with the lap, or fixed: a law tuned elsewhere). A family is a :class:`ControlLaw`
subclass registered through the entry-point group ``aerokit`` (hook ``aerokit_register_laws``,
``registry.add_law(name, cls)``), as devices are; built-ins: ``constant``, ``linear``,
``quadratic`` and ``table`` (docs/control-laws.md).

The basis is written once, in CasADi, and serves both the NLP (symbolic signals) and the fit of
a law to a solved lap (:func:`basis_matrix`, numeric signals). Signals are dimensionless: each
is divided by its typical size (:data:`SIGNALS`) before a family sees it, so the weights are in
the control's unit.
"""

from __future__ import annotations

import abc
import math
from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

import attrs
import casadi as ca
import numpy as np

from .variables import VarSpec

#: the signals a law may read, with their unit and typical size (the divisor that makes them
#: dimensionless): what a car's sensors measure at the point (speed, accelerations, yaw rate,
#: steering angle) and the driver's demands as the powertrain reports them
#: (:meth:`~aerokit.Powertrain.demands`: drive 1 at full drive torque, brake 1 at full brake
#: torque). A law also reads its device's own states, as ``"state.<name>"`` (typical size: the
#: state's scale).
SIGNALS: dict[str, tuple[str, float]] = {
    "vx": ("m/s", 50.0),
    "ax": ("m/s^2", 9.81),
    "ay": ("m/s^2", 9.81),
    "yaw_rate": ("rad/s", 1.0),
    "steer": ("rad", 0.1),
    "drive": ("1", 1.0),
    "brake": ("1", 1.0),
}
#: the prefix of a device's own state among a law's signals
STATE_PREFIX = "state."


def is_signal(name: str) -> bool:
    """True for a name a law may read: one of :data:`SIGNALS`, or ``"state.<name>"`` (a state of
    the device the law commands; whether it has one is checked when the law is put on it)."""
    return name in SIGNALS or (name.startswith(STATE_PREFIX) and name[len(STATE_PREFIX):].isidentifier())


def signal_names() -> str:
    """The signals a law may read, for messages."""
    return ", ".join(SIGNALS) + ", state.<name> (a state of the device)"


@attrs.frozen(kw_only=True)
class Coefficient:
    """One weight of a law: its local name, bounds (in the control's unit) and initial value."""

    name: str
    lower: float = -math.inf
    upper: float = math.inf
    initial: float = 0.0


class ControlLaw(abc.ABC):
    """A family of control laws (see the module's docstring). Built as
    ``Cls(config=..., control=..., sizes=...)`` with the family's validated attrs ``Config``, the
    :class:`~aerokit.VarSpec` of the control it commands and the typical sizes of the device's
    states it may read (``{"state.<name>": scale}``; :meth:`size` gives any signal's)."""

    #: attrs class (frozen, kw_only) of the family's own keys of the device's ``law`` table
    Config: ClassVar[type]
    #: one-line description shown by ``aerokit plugins``
    summary: ClassVar[str] = ""

    def __init__(self, *, config: Any, control: VarSpec, sizes: Mapping[str, float] | None = None):
        self.config = config
        self.control = control
        self.sizes = dict(sizes or {})

    def size(self, signal: str) -> float:
        """The typical size that divides ``signal`` before :meth:`basis` sees it."""
        return signal_size(signal, self.sizes)

    @abc.abstractmethod
    def inputs(self) -> Sequence[str]:
        """The signals the law reads (names of :data:`SIGNALS`)."""

    @abc.abstractmethod
    def coefficients(self) -> Sequence[Coefficient]:
        """The law's weights, one per basis function, in the order of :meth:`basis`."""

    @abc.abstractmethod
    def basis(self, signals: Mapping[str, Any]) -> Sequence[Any]:
        """The basis functions at one point, CasADi expressions of ``signals`` (each input by
        name, divided by its typical size in :data:`SIGNALS`), one per coefficient."""


def signal_size(name: str, sizes: Mapping[str, float] | None = None) -> float:
    """The typical size that makes signal ``name`` dimensionless: ``sizes[name]`` where given (a
    device state's scale), else its :data:`SIGNALS` entry."""
    if sizes and name in sizes:
        return float(sizes[name])
    return SIGNALS[name][1]


def law_value(law: ControlLaw, signals: Mapping[str, Any], weights: Sequence[Any]) -> Any:
    """u = sum_i c_i b_i(signals): the control a law commands, from raw (dimensional) ``signals``."""
    scaled = {k: signals[k] / law.size(k) for k in law.inputs()}
    return sum(c * b for c, b in zip(weights, law.basis(scaled)))


def basis_matrix(law: ControlLaw, signals: Mapping[str, np.ndarray]) -> np.ndarray:
    """(points, coefficients): the basis at numeric raw ``signals`` (arrays of one length), the
    matrix of a least-squares fit of the weights to a control's values."""
    names = list(law.inputs())
    syms = [ca.SX.sym(n.replace(".", "_")) for n in names]
    rows = law.basis({n: s for n, s in zip(names, syms)})
    if not names:  # a law of no signal (a constant): its basis is numbers
        return np.array([[float(ca.evalf(ca.SX(b))) for b in rows]])
    f = ca.Function("basis", syms, [ca.vertcat(*rows)])
    n = len(np.asarray(signals[names[0]])) if names else 1
    args = [np.asarray(signals[k], float).reshape(1, -1) / law.size(k) for k in names]
    return np.asarray(f.map(n)(*args)).T.reshape(n, len(rows))
