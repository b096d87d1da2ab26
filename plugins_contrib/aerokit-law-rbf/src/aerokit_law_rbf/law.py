"""The ``rbf`` law family: u = sum_i c_i b_i(signals), b_i normalised Gaussian radial basis
functions over one or two signals.

Over one signal x (scaled, as the law sees it) with n centres x_k spread evenly over its range
and spacing h, the Gaussians are g_k = exp(-(x - x_k)^2 / (2 s^2)) with s = width * h, and the
basis b_k = g_k / sum_j g_j. Over two signals the basis is the tensor product of the two
(normalising the products is the product of the normalised ones). The basis functions are
positive and sum to one at every point: the law commands a weighted mean of its weights, so
weights within the control's bounds keep the law within them. Outside its ranges the law tends
to its edge weights (the nearest centre's Gaussian dominates).

Each Gaussian is evaluated relative to the largest at the point (the normalisation does not
change), so a narrow width or a signal far outside the range never gives 0 / 0.
"""

from __future__ import annotations

import itertools
import math

import attrs
import casadi as ca

from aerokit import Coefficient, ControlLaw, is_signal, signal_names
from aerokit.config import field, gt

#: the default range of each chassis signal (raw units), as aerokit's ``table`` law has them; a
#: device's state (``state.<name>``) has none
DEFAULT_RANGES = {"vx": (10.0, 95.0), "ax": (-20.0, 15.0), "ay": (-20.0, 20.0), "yaw_rate": (-1.5, 1.5),
                  "steer": (-0.1, 0.1), "drive": (0.0, 1.0), "brake": (0.0, 1.0)}
#: the number of centres per signal
CENTRES = (2, 12)


def _inputs(_inst, attr, value):
    if not 1 <= len(value) <= 2:
        raise ValueError(f"give one or two signals, e.g. [\"vx\", \"ay\"] (got {list(value)})")
    for name in value:
        if not is_signal(name):
            raise ValueError(f"unknown signal {name!r}; the signals a law may read: {signal_names()}")
    if len(set(value)) != len(value):
        raise ValueError(f"a signal is named twice (got {list(value)})")


def _centres(_inst, attr, value):
    if not all(CENTRES[0] <= k <= CENTRES[1] for k in value):
        raise ValueError(f"give a whole number from {CENTRES[0]} to {CENTRES[1]} per input (got {list(value)})")


def _ranges(_inst, attr, value):
    for r in value:
        if len(r) != 2 or not all(map(math.isfinite, r)) or not r[0] < r[1]:
            raise ValueError(f"give one [low, high] of finite numbers, low < high, per input (got "
                             f"{[list(x) for x in value]})")


@attrs.frozen(kw_only=True)
class RBFConfig:
    """The rbf family's keys of a device's ``law`` table."""

    inputs: tuple[str, ...] = field(unit="-", doc="one or two signals, e.g. [\"vx\", \"ay\"]", converter=tuple,
                                    validator=_inputs)
    centres: tuple[int, ...] = field(unit="-", doc=f"centres per input, {CENTRES[0]} to {CENTRES[1]} (one weight "
                                     "per centre, or per pair of centres over two inputs)", converter=tuple,
                                     validator=_centres)
    ranges: tuple[tuple[float, ...], ...] = field(
        default=(), converter=lambda rs: tuple(tuple(r) for r in rs), validator=_ranges, unit="-",
        doc="[low, high] of each input, in its unit, over which the centres are spread (default: "
            + ", ".join(f"{k} {a:g} to {b:g}" for k, (a, b) in DEFAULT_RANGES.items())
            + "; required for a state.<name>)")
    width: float = field(default=1.0, unit="-", validator=gt(0.0),
                         doc="of each Gaussian (its standard deviation), as a share of the spacing of the centres")

    def __attrs_post_init__(self):
        if len(self.centres) != len(self.inputs):
            raise ValueError(f"centres: give one number of centres per input ({len(self.inputs)}), "
                             f"got {list(self.centres)}")
        if self.ranges and len(self.ranges) != len(self.inputs):
            raise ValueError(f"ranges: give one [low, high] per input ({len(self.inputs)}), "
                             f"got {[list(r) for r in self.ranges]}")
        if not self.ranges and any(n not in DEFAULT_RANGES for n in self.inputs):
            raise ValueError("ranges: a device's state has no default range; give [low, high] of each input, "
                             "e.g. ranges = [[0.0, 10.0]]")


class RBFLaw(ControlLaw):
    """Normalised Gaussian radial basis functions over one or two signals (a partition of unity)."""

    Config = RBFConfig
    summary = "normalised Gaussian radial basis functions over one or two signals, e.g. vx and ay"

    def inputs(self):
        return self.config.inputs

    def ranges(self) -> list[tuple[float, float]]:
        """Each input's [low, high], scaled as the basis sees it (divided by its typical size)."""
        raw = self.config.ranges or [DEFAULT_RANGES[n] for n in self.config.inputs]
        return [(a / self.size(n), b / self.size(n)) for n, (a, b) in zip(self.config.inputs, raw)]

    def coefficients(self):
        """One weight per centre (``w<i>``), or per pair of centres over two inputs (``w<i>_<j>``),
        each within the control's bounds and starting at its initial value."""
        u = self.control
        return tuple(Coefficient(name="w" + "_".join(map(str, i)), lower=u.lower, upper=u.upper, initial=u.initial)
                     for i in itertools.product(*map(range, self.config.centres)))

    def basis(self, signals):
        per = [rbf_basis(signals[n], lo, hi, k, self.config.width)
               for n, (lo, hi), k in zip(self.config.inputs, self.ranges(), self.config.centres)]
        return [math.prod(b) for b in itertools.product(*per)]  # in the order of coefficients()


def rbf_basis(x, lo: float, hi: float, n: int, width: float = 1.0) -> list:
    """The ``n`` normalised Gaussians at ``x`` (a number or CasADi expression), centred evenly on
    [lo, hi] with standard deviation ``width`` times the spacing of the centres; they sum to one."""
    h = (hi - lo) / (n - 1)
    z2 = [((x - (lo + k * h)) / (width * h)) ** 2 for k in range(n)]
    nearest = z2[0]
    for z in z2[1:]:
        nearest = ca.fmin(nearest, z)
    g = [ca.exp(-0.5 * (z - nearest)) for z in z2]  # the largest is exp(0) = 1: the sum is never 0
    total = sum(g[1:], g[0])
    return [gk / total for gk in g]
