"""Fit a control law to a solved lap: the weights that best reproduce a device's controls from the
signals along the lap (least squares over every point of the result), for the initial guess of
a closed-loop solve or as a fixed law to run elsewhere (``aerokit law fit``, docs/control-laws.md).
"""

from __future__ import annotations

from collections.abc import Sequence

import attrs
import casadi as ca
import numpy as np

from ..config.document import Document
from ..config.laws import law_config
from ..config.load import validate
from ..config.tomlwrite import dumps
from ..contract.errors import ConfigError
from ..contract.laws import STATE_PREFIX, basis_matrix
from ..ocp.build import build_model
from ..results.record import Result

#: the result channel of each signal
CHANNELS = {"vx": "vx", "ax": "ax", "ay": "ay", "yaw_rate": "r", "steer": "delta"}


@attrs.frozen(kw_only=True)
class LawFit:
    """The fitted weights of each control, with the fit's error over the lap's points."""

    device: str
    plugin: str
    form: str
    law_table: dict  # the family's own keys (inputs, knots, ...)
    weights: dict  # control -> list of weights
    rms: dict  # control -> RMS error, in the control's unit
    worst: dict  # control -> largest error
    unit: dict  # control -> unit
    points: int

    def toml(self, *, fixed: bool, origin: str) -> str:
        """A configuration fragment that sets this law on the device (devices merge by name)."""
        law = {"form": self.form, **self.law_table, "fixed": fixed,
               "coefficients": {c: [float(f"{w:.6g}") for w in ws] for c, ws in self.weights.items()}}
        head = [f"# a {self.form} law of devices.{self.device}, fitted by aerokit law fit to {origin}",
                "# (least squares over the lap's points); error, in the control's unit:"]
        head += [f"#   {c}: rms {self.rms[c]:.4g} {self.unit[c]}, largest {self.worst[c]:.4g} {self.unit[c]} over "
                 f"{self.points} points" for c in self.weights]
        head.append("# extends = [\"RUN.toml\", \"THIS.toml\"] puts it on that run's device of this name")
        body = dumps({"devices": [{"name": self.device, "plugin": self.plugin, "law": law}]})
        return "\n".join(head) + "\n" + body


def fit_law(result: Result, registry, device: str, form: str, law_table: dict,
            controls: Sequence[str] = ()) -> LawFit:
    """Fit a law of family ``form`` (its own keys in ``law_table``) to the controls of ``device`` in
    ``result``; ConfigError naming what is wrong (an unknown device, a static one, a bad law)."""
    cfg = validate(Document.parse(result.config_text, name="<result>"), registry)
    comp = next((d for d in cfg.devices if d.name == device), None)
    if comp is None:
        raise ConfigError(f"--device: the result has no device {device!r}; its devices: "
                          f"{', '.join(d.name for d in cfg.devices) or '(none)'}")
    if form == "table" and "ranges" not in law_table and isinstance(law_table.get("inputs"), (list, tuple)):
        law_table = {**law_table, "ranges": [_span(result, k, device) for k in law_table["inputs"]]}
    problems: list[str] = []
    law = law_config({"form": form, **law_table, "controls": list(controls)}, "law", registry, problems)
    if problems or law is None:
        raise ConfigError(problems or ["law: form = \"schedule\" has nothing to fit"])
    model = build_model(cfg)
    dev = next(d for d in model.devices if d.name == device)
    specs = {c.name: c for c in dev.controls()}
    if not specs:
        raise ConfigError(f"--device: {device} has no controls in this result (static settings only)")
    chosen = list(controls) or list(specs)
    bad = [c for c in chosen if c not in specs]
    if bad:
        raise ConfigError(f"--controls: {', '.join(bad)} is not a control of {device}; its controls: "
                          f"{', '.join(specs)}")
    sizes = {STATE_PREFIX + x.name: x.scale for x in dev.states()}
    weights, rms, worst, unit = {}, {}, {}, {}
    for c in chosen:
        fam = law.cls(config=law.config, control=specs[c], sizes=sizes)
        signals = {k: _signal(result, model.powertrain, device, k, sizes) for k in fam.inputs()}
        u = np.asarray(result[f"{device}.{c}"], float)
        B = basis_matrix(fam, signals) if fam.inputs() else np.ones((u.size, 1))
        w = _ridge(B, u)
        lo = np.array([x.lower for x in fam.coefficients()])
        hi = np.array([x.upper for x in fam.coefficients()])
        w = np.clip(w, lo, hi)  # a table's weights inside the control's bounds: the law stays inside them
        err = B @ w - u
        weights[c], rms[c], worst[c] = w.tolist(), float(np.sqrt(np.mean(err ** 2))), float(np.max(np.abs(err)))
        unit[c] = specs[c].unit
    return LawFit(device=device, plugin=comp.plugin, form=form, law_table=law_table, weights=weights, rms=rms,
                  worst=worst, unit=unit, points=int(np.asarray(result["vx"]).size))


def _signal(result: Result, powertrain, device: str, signal: str, sizes) -> np.ndarray:
    """``signal`` at every point of ``result``: a chassis channel, a state of ``device``, or a
    demand the powertrain computes from its controls (:meth:`~aerokit.Powertrain.demands`)."""
    if signal in CHANNELS:
        return np.asarray(result[CHANNELS[signal]], float)
    if signal.startswith(STATE_PREFIX):
        if signal not in sizes:
            raise ConfigError(f"--inputs: {signal} is not a state of {device}; its states: "
                              f"{', '.join(sizes) or '(none)'}")
        return np.asarray(result[f"{device}.{signal[len(STATE_PREFIX):]}"], float)
    specs = [*powertrain.controls(), *powertrain.parameters(), *powertrain.states()]
    syms = {x.name: ca.SX.sym(x.name) for x in specs}
    demands = powertrain.demands(syms)
    if signal not in demands:
        raise ConfigError(f"--inputs: the result's powertrain gives no {signal} demand")
    f = ca.Function("demand", list(syms.values()), [demands[signal]])
    params = {p.name: p.value for p in result.parameters}
    n = np.asarray(result["vx"]).size
    args = [np.asarray(result[k], float).reshape(1, -1) if k in result.trajectory else np.full((1, n), params[k])
            for k in syms]
    return np.asarray(f.map(n)(*args), float).reshape(-1)


def _span(result: Result, signal: str, device: str) -> list[float]:
    """A table's range of ``signal``: what the lap spans, 2 % wider each side (rounded)."""
    channel = CHANNELS.get(signal) or (f"{device}.{signal[len(STATE_PREFIX):]}" if isinstance(signal, str)
                                       and signal.startswith(STATE_PREFIX) else None)
    if channel not in result.trajectory:
        return [0.0, 1.0]  # a demand (0 to 1), or law_config names the unknown signal
    x = np.asarray(result[channel], float)
    pad = 0.02 * (x.max() - x.min()) or 1e-3
    return [float(f"{x.min() - pad:.4g}"), float(f"{x.max() + pad:.4g}")]


def _ridge(B: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Least squares with a small pull (1e-6 of the mean curvature) towards the mean control, so
    that a weight the lap's points hardly reach stays near it instead of taking any value."""
    n = B.shape[1]
    lam = 1e-6 * np.trace(B.T @ B) / n
    prior = np.full(n, u.mean()) if n > 1 else np.zeros(n)
    return np.linalg.solve(B.T @ B + lam * np.eye(n), B.T @ u + lam * prior)
