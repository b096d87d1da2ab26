"""aerokit's control-law families (docs/control-laws.md), registered like any third party's.

- ``constant``: u = c0, one weight (the static setting, optimised: the check that a law
  reproduces the static car);
- ``linear``: u = c0 + sum_i c_i t_i over chosen terms, each a signal or its square (``"vx^2"``);
- ``quadratic``: every monomial of the chosen signals up to degree 2;
- ``table``: a smooth table over one or two signals, a tensor product of clamped B-splines with
  ``knots`` weights per signal over ``ranges``. The B-splines sum to one, so a table whose
  weights lie within the control's bounds commands values within them.
"""

from __future__ import annotations

import math

import attrs
import casadi as ca
from attrs import validators as v

from aerokit import Coefficient, ControlLaw, hookimpl, is_signal, signal_names


def _signal(name: str) -> str:
    if not is_signal(name):
        raise ValueError(f"unknown signal {name!r}; the signals a law may read: {signal_names()}")
    return name


def _terms(instance, attribute, value):
    for t in value:
        base, _, power = t.partition("^")
        _signal(base)
        if power not in ("", "2"):
            raise ValueError(f"term {t!r}: a term is a signal or its square (e.g. \"vx^2\")")


def _signals(instance, attribute, value):
    for t in value:
        _signal(t)


def _tuple_of_str(value):
    if isinstance(value, str) or not all(isinstance(x, str) for x in value):
        raise TypeError("must be a list of signal names, e.g. [\"vx\", \"ay\"]")
    return tuple(value)


class _Static(ControlLaw):
    def _centre(self) -> Coefficient:
        u = self.control
        return Coefficient(name="c0", lower=u.lower, upper=u.upper, initial=u.initial)


@attrs.frozen(kw_only=True)
class ConstantConfig:
    pass


class ConstantLaw(_Static):
    """u = c0: the control held at one optimised value over the lap."""

    Config = ConstantConfig
    summary = "a constant: the control held at one optimised value"

    def inputs(self):
        return ()

    def coefficients(self):
        return (self._centre(),)

    def basis(self, signals):
        return (1.0,)


@attrs.frozen(kw_only=True)
class LinearConfig:
    inputs: tuple = attrs.field(converter=_tuple_of_str, validator=[_terms, v.min_len(1)],
                                metadata={"unit": "-", "doc": "terms: signals or their squares, "
                                          "e.g. [\"vx^2\", \"ax\", \"ay\"]"})


class LinearLaw(_Static):
    """u = c0 + sum_i c_i t_i, each term t_i a signal (divided by its typical size) or its square."""

    Config = LinearConfig
    summary = "linear in chosen terms (signals or their squares), e.g. vx^2, ax, ay"

    def inputs(self):
        return tuple(dict.fromkeys(t.partition("^")[0] for t in self.config.inputs))

    def coefficients(self):
        return (self._centre(), *[Coefficient(name=f"c_{_name(t)}") for t in self.config.inputs])

    def basis(self, signals):
        out = [1.0]
        for t in self.config.inputs:
            base, _, power = t.partition("^")
            out.append(signals[base] ** 2 if power else signals[base])
        return out


@attrs.frozen(kw_only=True)
class QuadraticConfig:
    inputs: tuple = attrs.field(converter=_tuple_of_str, validator=[_signals, v.min_len(1)],
                                metadata={"unit": "-", "doc": "signals, e.g. [\"vx\", \"ay\"]"})


class QuadraticLaw(_Static):
    """Every monomial of the chosen signals up to degree 2: 1, x_i, x_i x_j (i <= j)."""

    Config = QuadraticConfig
    summary = "quadratic in chosen signals (every monomial up to degree 2)"

    def _pairs(self):
        x = self.config.inputs
        return [(i, j) for i in range(len(x)) for j in range(i, len(x))]

    def inputs(self):
        return self.config.inputs

    def coefficients(self):
        x = self.config.inputs
        return (self._centre(), *[Coefficient(name=f"c_{n}") for n in x],
                *[Coefficient(name=f"c_{x[i]}_{x[j]}") for i, j in self._pairs()])

    def basis(self, signals):
        x = [signals[n] for n in self.config.inputs]
        return [1.0, *x, *[x[i] * x[j] for i, j in self._pairs()]]


#: the default range of each signal a table spans (raw units), where the config gives none
DEFAULT_RANGES = {"vx": (10.0, 95.0), "ax": (-20.0, 15.0), "ay": (-20.0, 20.0), "yaw_rate": (-1.5, 1.5),
                  "steer": (-0.1, 0.1), "drive": (0.0, 1.0), "brake": (0.0, 1.0)}


@attrs.frozen(kw_only=True)
class TableConfig:
    inputs: tuple = attrs.field(converter=_tuple_of_str, validator=[_signals, v.min_len(1), v.max_len(2)],
                                metadata={"unit": "-", "doc": "one or two signals, e.g. [\"vx\", \"ay\"]"})
    knots: tuple = attrs.field(converter=tuple, metadata={"unit": "-", "doc": "weights per signal (2 to 12)"})
    ranges: tuple = attrs.field(default=(), converter=tuple,
                                metadata={"unit": "-", "doc": "[low, high] of each signal, in its unit "
                                          "(default: " + ", ".join(f"{k} {a:g} to {b:g}"
                                                                   for k, (a, b) in DEFAULT_RANGES.items()) + ")"})
    degree: int = attrs.field(default=3, validator=[v.instance_of(int), v.ge(1), v.le(3)],
                              metadata={"unit": "-", "doc": "of the B-splines (1: piecewise linear)"})

    def __attrs_post_init__(self):
        if len(self.knots) != len(self.inputs) or not all(isinstance(k, int) and 2 <= k <= 12 for k in self.knots):
            raise ValueError(f"knots: give one whole number from 2 to 12 per input ({len(self.inputs)}), "
                             f"got {list(self.knots)}")
        if not self.ranges and any(n not in DEFAULT_RANGES for n in self.inputs):
            raise ValueError("ranges: a device's state has no default range; give [low, high] of each input, "
                             "e.g. ranges = [[0.0, 10.0]]")
        if self.ranges and (len(self.ranges) != len(self.inputs) or not all(
                len(r) == 2 and all(isinstance(x, (int, float)) and math.isfinite(x) for x in r) and r[0] < r[1]
                for r in self.ranges)):
            raise ValueError(f"ranges: give one [low, high] with low < high per input, got {list(self.ranges)}")


class TableLaw(ControlLaw):
    """A smooth table over one or two signals: u = sum c_ij B_i(x1) B_j(x2), clamped B-splines."""

    Config = TableConfig
    summary = "a smooth table (B-splines) over one or two signals, e.g. vx and ay"

    def inputs(self):
        return self.config.inputs

    def ranges(self) -> list[tuple[float, float]]:
        """Each input's [low, high], scaled as the basis sees it."""
        raw = self.config.ranges or [DEFAULT_RANGES[n] for n in self.config.inputs]
        return [(a / self.size(n), b / self.size(n)) for n, (a, b) in zip(self.config.inputs, raw)]

    def coefficients(self):
        u = self.control
        idx = [()]
        for k in self.config.knots:
            idx = [(*i, j) for i in idx for j in range(k)]
        return tuple(Coefficient(name="c" + "_".join(map(str, i)), lower=u.lower, upper=u.upper, initial=u.initial)
                     for i in idx)

    def basis(self, signals):
        per = [bspline_basis(signals[n], lo, hi, k, min(self.config.degree, k - 1))
               for n, (lo, hi), k in zip(self.config.inputs, self.ranges(), self.config.knots)]
        out = [1.0]
        for b in per:
            out = [a * c for a in out for c in b]
        return out


def bspline_basis(x, lo: float, hi: float, n: int, p: int) -> list:
    """The ``n`` clamped uniform B-splines of degree ``p`` on [lo, hi] at ``x`` (clamped to the
    range), by the Cox-de Boor recursion; they sum to one."""
    inner = [lo + (hi - lo) * i / (n - p) for i in range(1, n - p)]
    t = [lo] * (p + 1) + inner + [hi] * (p + 1)
    x = ca.fmin(ca.fmax(x, lo), hi - 1e-9 * (hi - lo))
    b = [ca.if_else(ca.logic_and(x >= t[i], x < t[i + 1]), 1.0, 0.0) for i in range(len(t) - 1)]
    for d in range(1, p + 1):
        nxt = []
        for i in range(len(t) - 1 - d):
            left = (x - t[i]) / (t[i + d] - t[i]) * b[i] if t[i + d] > t[i] else 0.0
            right = (t[i + d + 1] - x) / (t[i + d + 1] - t[i + 1]) * b[i + 1] if t[i + d + 1] > t[i + 1] else 0.0
            nxt.append(left + right)
        b = nxt
    return b


def _name(term: str) -> str:
    return term.replace("^2", "2")


@hookimpl
def aerokit_register_laws(registry):
    """Register the ``constant``, ``linear``, ``quadratic`` and ``table`` law families."""
    registry.add_law("constant", ConstantLaw)
    registry.add_law("linear", LinearLaw)
    registry.add_law("quadratic", QuadraticLaw)
    registry.add_law("table", TableLaw)
