"""``aerokit plugins new KIND NAME``: write the skeleton of a plugin package that installs and passes
its own tests before the author changes a line.

The skeleton uses only aerokit's public API (``aerokit``, ``aerokit.config``, ``aerokit.testing``),
registers through an ``aerokit`` entry point exactly as the built-ins do, and carries a README, a
test file and a pyproject. Each kind shows what its interface allows: the device a control or,
in its static mode, a design parameter, and an output; the powertrain a design parameter that can
also be made a control, a limit and an output; the tyre and the track source the methods aerokit
calls. Files are written into a new folder; an existing folder is refused.
"""

from __future__ import annotations

import keyword
import re
from pathlib import Path

from aerokit.core.contract.errors import AerokitError
from aerokit.core.results.atomic import write_text

KINDS = ("device", "tyre", "powertrain", "track")

_PYPROJECT = '''[build-system]
requires = ["setuptools>=77"]
build-backend = "setuptools.build_meta"

[project]
name = "{dist}"
version = "0.1.0"
description = "{summary}"
requires-python = ">=3.11"
dependencies = ["aerokit>=0.1"]

[project.optional-dependencies]
test = ["pytest>=7.4"]

[project.entry-points.aerokit]
{name} = "{module}"

[tool.setuptools.packages.find]
where = ["src"]
'''

_INIT = '''"""{dist}: {summary}."""

from aerokit import hookimpl

from .{kind} import {exports}

__all__ = [{all}]
__version__ = "0.1.0"
AEROKIT_PLUGIN_API = 1  # the aerokit plugin interface this package was written for


@hookimpl
def aerokit_register_{hook}(registry):
    """Register the ``{name}`` {kind}."""
    {register}
'''

_DEVICE = '''"""The ``{name}`` device: a deployable aero element (0 stowed, 1 deployed).

``mode = "active"``: the deployment is a control over the lap (rate-limited, regularised);
``mode = "static"``: one deployment for the whole lap, a design parameter that the configuration
fixes (``static_deploy = 0.5``) or lets aerokit optimise (``static_deploy = {{ optimise = true }}``).
Either way ``aero()`` and ``outputs()`` read it as ``values["deploy"]``. Its output is the
downforce it adds, in N.

Replace the coefficients by your CFD's. Coefficients refer to the vehicle's frontal area A_ref
and the dynamic pressure of its speed vx (aerokit's docs/plugins.md: units, signs, and why
CL_left + CL_right must equal CL_front + CL_rear).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import attrs

from aerokit import AeroCoefficients, Device, Output, ParamSpec, PointState, VarSpec
from aerokit.config import Param, between, field, gt, height_field, one_of, weights3


@attrs.frozen(kw_only=True)
class {cls}Config:
    mode: str = field(default="active", validator=one_of("active", "static"),
                      doc="'active': the deployment is a control over the lap; 'static': one deployment for the "
                          "lap, static_deploy")
    static_deploy: Param = field(unit="-", range=(0.0, 1.0), default=Param(value=1.0),
                                 doc="the deployment when static: a number (fixed) or {{ optimise = true, min, max, "
                                     "value }} (optimised)")
    drag_delta: float = field(unit="-", default=0.010, doc="change of C_D when fully deployed")
    lift_delta: float = field(unit="-", default=-0.060,
                              doc="change of C_L when fully deployed (< 0: more downforce)")
    front_share: float = field(unit="-", default=0.0, validator=between(0.0, 1.0),
                               doc="share of the lift change on the front axle")
    rate_limit: float = field(unit="1/s", default=2.0, validator=gt(0.0),
                              doc="largest deployment rate when active (fully deployed in 1/rate seconds)")
    regularisation: tuple[float, ...] = field(unit="-", default=(0.0, 0.0, 0.1), validator=weights3,
                                              doc="r0, r1, r2 of Eq. (43) on an active deployment")
    height: float | None = height_field()


class {cls}(Device):
    """{summary}."""

    Config = {cls}Config
    summary = "{summary}"

    def controls(self) -> Sequence[VarSpec]:
        c = self.config
        if c.mode != "active":
            return ()
        return (VarSpec(name="deploy", unit="-", lower=0.0, upper=1.0, scale=1.0, initial=0.0,
                        rate_limit=c.rate_limit, regularisation=c.regularisation,
                        description="deployment (0 stowed, 1 deployed)"),)

    def parameters(self) -> Sequence[ParamSpec]:
        if self.config.mode != "static":
            return ()
        return (self.config.static_deploy.spec("deploy", "-", (0.0, 1.0), description="static deployment"),)

    def aero(self, values: Mapping[str, Any]) -> AeroCoefficients:
        c = self.config
        d = values["deploy"]  # the control or the parameter: one local name either way
        lift = c.lift_delta * d
        # the lift change splits between the axles by front_share and equally between the sides,
        # so CL_left + CL_right = CL_front + CL_rear (a symmetric device: no side force)
        return AeroCoefficients(CD=c.drag_delta * d, CL_front=c.front_share * lift,
                                CL_rear=(1.0 - c.front_share) * lift, CL_left=0.5 * lift, CL_right=0.5 * lift)

    def outputs(self, values: Mapping[str, Any], point: PointState) -> Sequence[Output]:
        v = self.context.vehicle
        q = 0.5 * v.air_density * v.frontal_area * point.vx ** 2  # dynamic pressure times A_ref
        return (Output(name="downforce", expr=-q * self.config.lift_delta * values["deploy"], unit="N",
                       description="downforce this device adds"),)
'''

_TYRE = '''"""The ``{name}`` tyre: a linear-saturating tyre, F = D tanh(C s / D) with D = mu(Fz) Fz.

Replace the model by yours; keep forces smooth (IPOPT needs exact second derivatives). A tyre
adds no controls, design parameters or outputs (aerokit records every tyre force itself); its
options are configuration values, whose lap-time sensitivity `aerokit run --sensitivity
tyre.mu0` reports. Units and signs: aerokit's docs/plugins.md.
"""

from __future__ import annotations

from typing import Any

import attrs
import casadi as ca

from aerokit import Tyre
from aerokit.config import field, gt


@attrs.frozen(kw_only=True)
class {cls}Config:
    Fz0: float = field(unit="N", default=4905.0, validator=gt(0.0), doc="nominal load")
    mu0: float = field(unit="-", default=1.4, validator=gt(0.0), doc="friction coefficient at Fz0")
    load_sensitivity: float = field(unit="-", default=-0.6, doc="d mu / d (Fz/Fz0 - 1)")
    longitudinal_stiffness: float = field(unit="-", default=20.0, validator=gt(0.0),
                                          doc="dFx/dslip_ratio per unit load")
    cornering_stiffness: float = field(unit="1/rad", default=18.0, validator=gt(0.0),
                                       doc="dFy/dslip_angle per unit load")


class {cls}(Tyre):
    """{summary}."""

    Config = {cls}Config
    summary = "{summary}"

    def friction(self, fz: Any) -> Any:
        c = self.config
        return c.mu0 + c.load_sensitivity * (fz - c.Fz0) / c.Fz0

    def forces(self, slip_ratio: Any, slip_angle: Any, fz: Any) -> tuple[Any, Any]:
        c = self.config
        d = self.friction(fz) * fz
        fx = d * ca.tanh(c.longitudinal_stiffness * fz * slip_ratio / d)
        fy = d * ca.tanh(c.cornering_stiffness * fz * slip_angle / d)
        return fx, fy

    def nominal_load(self) -> float:
        return self.config.Fz0

    def load_range(self) -> tuple[float, float]:
        # up to twice the nominal load, and below the load at which the friction coefficient is zero
        c = self.config
        top = 2.0 * c.Fz0
        if c.load_sensitivity < 0:
            top = min(top, c.Fz0 * (1.0 - c.mu0 / c.load_sensitivity))
        return 0.0, top

    def peak_slip(self) -> tuple[float, float]:
        # tanh saturates: 2 / stiffness is where it reaches 96 % of its limit
        c = self.config
        return 2.0 * c.mu0 / c.longitudinal_stiffness, 2.0 * c.mu0 / c.cornering_stiffness
'''

_POWERTRAIN = '''"""The ``{name}`` powertrain: one motor driving the rear wheels through an open differential
(equal torque left and right), with a torque and a power limit, and brakes on all four wheels.

The brake balance (the front share of the brake torque) is a design parameter, fixed or
optimised (``brake_balance = {{ optimise = true, min = 0.5, max = 0.8 }}``); with
``brake_balance_mode = "active"`` it is a control over the lap instead. Its output is the
motor's power. Signs: a drive torque is positive, a brake torque negative (aerokit's
docs/plugins.md).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import attrs
import numpy as np

from aerokit import Constraint, Output, ParamSpec, Powertrain, VarSpec
from aerokit.config import Param, field, gt, one_of


@attrs.frozen(kw_only=True)
class {cls}Config:
    max_torque: float = field(unit="N m", default=3000.0, validator=gt(0.0),
                              doc="largest drive torque, both rear wheels together")
    max_power: float = field(unit="W", default=300e3, validator=gt(0.0), doc="largest drive power")
    max_wheel_speed: float = field(unit="rad/s", default=300.0, validator=gt(0.0),
                                   doc="rear wheel speed at which the drive torque ends (speed limit)")
    max_brake_torque: float = field(unit="N m", default=12000.0, validator=gt(0.0),
                                    doc="largest brake torque, all four wheels together")
    brake_balance_mode: str = field(default="static", validator=one_of("static", "active"),
                                    doc="'static': brake_balance is one value for the lap; 'active': a control")
    brake_balance: Param = field(unit="-", range=(0.0, 1.0), default=Param(value=0.6),
                                 doc="front share of the brake torque: a number or {{ optimise = true, min, max }}; "
                                     "when active, its min and max bound the control")
    rate_limit: float = field(unit="N m/s", default=2e4, validator=gt(0.0),
                              doc="largest rate of change of the drive and brake torques")


class {cls}(Powertrain):
    """{summary}."""

    Config = {cls}Config
    summary = "{summary}"

    def controls(self) -> Sequence[VarSpec]:
        c = self.config
        out = [VarSpec(name="Td", unit="N m", lower=0.0, upper=c.max_torque, scale=c.max_torque / 2,
                       rate_limit=c.rate_limit, description="drive torque (rear wheels together)"),
               VarSpec(name="Tb", unit="N m", lower=-c.max_brake_torque, upper=0.0, scale=c.max_brake_torque / 3,
                       rate_limit=c.rate_limit, description="brake torque (all wheels together, negative)")]
        if c.brake_balance_mode == "active":
            lo, hi = c.brake_balance.bounds((0.0, 1.0))
            out.append(VarSpec(name="brake_balance", unit="-", lower=lo, upper=hi, scale=1.0,
                               initial=c.brake_balance.value, rate_limit=2.0,
                               description="front share of the brake torque"))
        return tuple(out)

    def parameters(self) -> Sequence[ParamSpec]:
        if self.config.brake_balance_mode != "static":
            return ()
        return (self.config.brake_balance.spec("brake_balance", "-", (0.0, 1.0),
                                               description="front share of the brake torque"),)

    def wheel_torques(self, values: Mapping[str, Any]) -> tuple[Any, Any, Any, Any]:
        td, tb, front_share = values["Td"], values["Tb"], values["brake_balance"]
        front = 0.5 * front_share * tb
        rear = 0.5 * (td + (1.0 - front_share) * tb)
        return front, front, rear, rear

    def constraints(self, values: Mapping[str, Any], wheel_speeds: Sequence[Any]) -> Sequence[Constraint]:
        c = self.config
        rear_speed = 0.5 * (wheel_speeds[2] + wheel_speeds[3])
        td, tb = values["Td"], values["Tb"]
        return (Constraint(name="power", expr=td * rear_speed - c.max_power, scale=c.max_power),
                Constraint(name="wheel_speed", expr=rear_speed - c.max_wheel_speed, scale=c.max_wheel_speed),
                # no driving and braking at once: Td >= 0 and Tb <= 0, so -Td Tb >= 0; a sliver is allowed
                Constraint(name="drive_or_brake", expr=-td * tb / (c.max_torque * c.max_brake_torque),
                           upper=1e-3, scale=1e-3))

    def outputs(self, values: Mapping[str, Any], wheel_speeds: Sequence[Any]) -> Sequence[Output]:
        rear_speed = 0.5 * (wheel_speeds[2] + wheel_speeds[3])
        return (Output(name="power", expr=values["Td"] * rear_speed, unit="W", description="drive power"),)

    def max_drive_torque(self, wheel_speed: np.ndarray, params: Mapping[str, float]) -> np.ndarray:
        c = self.config
        w = np.maximum(np.asarray(wheel_speed, float), 1e-6)
        return np.where(w < c.max_wheel_speed, np.minimum(c.max_torque, c.max_power / w), 0.0)

    def guess_controls(self, total_torque: np.ndarray, params: Mapping[str, float]) -> dict[str, np.ndarray]:
        t = np.asarray(total_torque, float)
        c = self.config
        out = {{"Td": np.clip(t, 0.0, c.max_torque), "Tb": np.clip(t, -c.max_brake_torque, 0.0)}}
        if c.brake_balance_mode == "active":
            out["brake_balance"] = np.full(t.shape, c.brake_balance.value)
        return out
'''

_TRACK = '''"""The ``{name}`` track source: opens the track ``{name}``, a stadium of two straights joined
by half circles, generated (no file). Replace ``open()`` by a reader of your format: return a
Track (``aerokit.CentrelineTrack`` fits a smooth centre line through sampled points) for a name
or path that is yours, None otherwise (aerokit then asks the next source), and raise
``aerokit.TrackError`` naming the file and row for a file that is yours but wrong.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from aerokit import CentrelineTrack, Track, TrackInfo, TrackSource

STRAIGHT = 400.0  # m, each
RADIUS = 60.0  # m, of the half circles
WIDTH = 12.0  # m, edge to edge


def stadium(spacing: float = 2.0) -> np.ndarray:
    """Centre-line points (x, y) of the stadium, anticlockwise, ``spacing`` m apart."""
    straight = np.arange(0.0, STRAIGHT, spacing)
    arc = np.arange(0.0, np.pi, spacing / RADIUS)
    bottom = np.column_stack([straight, np.zeros_like(straight)])
    right = np.column_stack([STRAIGHT + RADIUS * np.sin(arc), RADIUS * (1 - np.cos(arc))])
    top = np.column_stack([STRAIGHT - straight, np.full_like(straight, 2 * RADIUS)])
    left = np.column_stack([-RADIUS * np.sin(arc), RADIUS * (1 + np.cos(arc))])
    return np.vstack([bottom, right, top, left])


class {cls}(TrackSource):
    """{summary}."""

    summary = "{summary}"

    def available(self, search_path: Sequence[Path]) -> list[TrackInfo]:
        return [TrackInfo(name="{name}", source="{name}", location="generated (stadium)")]

    def open(self, ref: str, search_path: Sequence[Path], *, smoothing: float) -> Track | None:
        if ref.strip().lower() != "{name}":
            return None  # not ours
        xy = stadium()
        n = len(xy)
        return CentrelineTrack(name="{name}", xy=xy, width_right=np.full(n, WIDTH / 2),
                               width_left=np.full(n, WIDTH / 2), smoothing=smoothing, sectors=(STRAIGHT,),
                               origin="generated:{name}")

    def searched(self, ref: str, search_path: Sequence[Path]) -> list[str]:
        return ["{name}: the generated stadium named {name}"]
'''

_TEST_HEAD = '''"""The ``{name}`` {kind} keeps aerokit's plugin contract and does what it says (run: pytest)."""

from importlib.metadata import entry_points

'''
_TEST_TAIL = '''

def test_registered_through_its_entry_point():
    (ep,) = [ep for ep in entry_points(group="aerokit") if ep.name == "{name}"]
    assert ep.dist.name == "{dist}"
'''
_TESTS = {
    "device": '''import casadi as ca
import pytest

from aerokit import PointState
from aerokit.testing import build, check_device

from {module} import {cls}


def test_contract_active():
    check_device({cls}, symmetric=True)


def test_contract_static_fixed_and_optimised():
    check_device({cls}, {{"mode": "static", "static_deploy": 0.5}}, symmetric=True)
    check_device({cls}, {{"mode": "static", "static_deploy": {{"optimise": True, "min": 0.0, "max": 1.0}}}},
                 symmetric=True)


def test_static_mode_is_a_design_parameter_not_a_control():
    dev = build({cls}, {{"mode": "static", "static_deploy": {{"optimise": True, "min": 0.2, "max": 0.8}}}})
    (p,) = dev.parameters()
    assert dev.controls() == () and (p.name, p.optimise, p.lower, p.upper) == ("deploy", True, 0.2, 0.8)


def test_downforce_output_at_full_deployment():
    dev = build({cls})
    d, vx = ca.SX.sym("d"), ca.SX.sym("vx")
    point = PointState(s=0.0, kappa=0.0, vx=vx, vy=0.0, yaw_rate=0.0, ax=0.0, ay=0.0)
    (out,) = dev.outputs({{"deploy": d}}, point)
    v = dev.context.vehicle
    got = float(ca.Function("f", [d, vx], [out.expr])(1.0, 50.0))
    assert got == pytest.approx(-0.5 * v.air_density * v.frontal_area * 50.0 ** 2 * dev.config.lift_delta)
    assert out.unit == "N" and got > 0
''',
    "tyre": '''import casadi as ca
import pytest

from aerokit.testing import build, check_tyre

from {module} import {cls}


def test_contract():
    check_tyre({cls})


def test_force_saturates_at_the_friction_limit():
    tyre = build({cls})
    fx, _ = tyre.forces(ca.DM(1.0), ca.DM(0.0), ca.DM(4905.0))
    assert float(fx) == pytest.approx(1.4 * 4905.0, rel=1e-6)
''',
    "powertrain": '''import casadi as ca
import numpy as np
import pytest

from aerokit.testing import build, check_powertrain

from {module} import {cls}


def test_contract_static_and_active_brake_balance():
    check_powertrain({cls})
    check_powertrain({cls}, {{"brake_balance": {{"optimise": True, "min": 0.5, "max": 0.8}}}})
    check_powertrain({cls}, {{"brake_balance_mode": "active", "brake_balance": {{"value": 0.6, "min": 0.5,
                                                                               "max": 0.8}}}})


def test_drive_goes_to_the_rear_and_brakes_split_by_the_balance():
    pt = build({cls})
    t = [float(x) for x in pt.wheel_torques({{"Td": ca.DM(1000.0), "Tb": ca.DM(-2000.0),
                                              "brake_balance": ca.DM(0.6)}})]
    assert t == pytest.approx([-600.0, -600.0, 100.0, 100.0])


def test_drive_torque_is_power_limited():
    pt = build({cls})
    got = pt.max_drive_torque(np.array([10.0, 200.0, 400.0]), {{"brake_balance": 0.6}})
    assert got == pytest.approx([3000.0, 1500.0, 0.0])
''',
    "track": '''import math

import pytest

from aerokit.testing import check_track_source

from {module} import {cls}


def test_contract():
    check_track_source({cls}(), "{name}")


def test_lap_length_is_the_stadiums():
    track = {cls}().open("{name}", [], smoothing=5.0)
    assert track.length == pytest.approx(2 * 400.0 + 2 * math.pi * 60.0, rel=2e-3)
''',
}

_README = '''# {dist}

{summary}: an [aerokit](https://pypi.org/project/aerokit/) {kind} plugin, generated by
`aerokit plugins new {kind} {name}`.

```bash
pip install -e ".[test]"     # from this folder
aerokit plugins              # lists {name} from distribution {dist}
aerokit plugins {name}{pad}  # its configuration keys
pytest                       # aerokit's contract checks and this package's own
```

Use it in a run configuration:

```toml
{usage}
```

The interfaces, units and sign conventions are in aerokit's docs/plugins.md.
'''

_USAGE = {
    "device": '[[devices]]\nname = "my_{name}"\nplugin = "{name}"\nmode = "static"\n'
              'static_deploy = {{ optimise = true, min = 0.0, max = 1.0, value = 0.5 }}',
    "tyre": '[tyre]                 # replaces the car\'s tyre: give every key without a default\nplugin = "{name}"\nmu0 = 1.4',
    "powertrain": '[powertrain]           # replaces the car\'s powertrain\nplugin = "{name}"\nmax_power = 300e3\n'
                  'brake_balance = {{ optimise = true, min = 0.5, max = 0.8, value = 0.6 }}',
    "track": '[track]\nname = "{name}"\nsource = "{name}"   # optional: the first source that knows the name opens it',
}
_SUMMARY = {"device": "a deployable aero device, active or static",
            "tyre": "a linear-saturating tyre model",
            "powertrain": "a rear-drive motor with brakes split by a brake balance",
            "track": "a generated stadium track"}
_BODY = {"device": _DEVICE, "tyre": _TYRE, "powertrain": _POWERTRAIN, "track": _TRACK}
_HOOK = {"device": "devices", "tyre": "tyres", "powertrain": "powertrains", "track": "tracks"}


def new_plugin(kind: str, name: str, directory: Path) -> list[Path]:
    """Write a plugin package skeleton for ``kind`` named ``name`` into ``directory``/aerokit-NAME."""
    if kind not in KINDS:
        raise AerokitError(f"plugin kind {kind!r} has no template; choose one of: {', '.join(KINDS)}")
    if not re.fullmatch(r"[a-z][a-z0-9_]*", name) or keyword.iskeyword(name):
        raise AerokitError(f"plugin name {name!r}: use lower-case letters, digits and underscores, "
                           "starting with a letter (it becomes the TOML plugin name and a Python identifier)")
    dist = "aerokit-" + name.replace("_", "-")
    module = "aerokit_" + name
    cls = "".join(part.capitalize() for part in name.split("_"))
    root = Path(directory) / dist
    if root.exists():
        raise AerokitError(f"{root} already exists; choose another name or folder (nothing was written)")
    fill = {"dist": dist, "module": module, "cls": cls, "name": name, "kind": kind, "hook": _HOOK[kind],
            "summary": _SUMMARY[kind], "pad": " " * max(0, 12 - len(name))}
    if kind == "track":
        fill.update(exports=cls, all=f'"{cls}"', register=f'registry.add_track_source("{name}", {cls}())')
    else:
        fill.update(exports=f"{cls}, {cls}Config", all=f'"{cls}", "{cls}Config"',
                    register=f'registry.add_{kind}("{name}", {cls})')
    fill["usage"] = _USAGE[kind].format(**fill)
    files = {
        root / "pyproject.toml": _PYPROJECT.format(**fill),
        root / "README.md": _README.format(**fill),
        root / "src" / module / "__init__.py": _INIT.format(**fill),
        root / "src" / module / f"{kind}.py": _BODY[kind].format(**fill),
        root / "tests" / f"test_{name}.py": (_TEST_HEAD + _TESTS[kind] + _TEST_TAIL).format(**fill),
    }
    try:
        root.mkdir(parents=True)  # new, so nothing in it can be someone else's
    except FileExistsError:
        raise AerokitError(f"{root} already exists; choose another name or folder (nothing was written)") from None
    except OSError as exc:
        raise AerokitError(f"cannot create {root}: {exc.strerror}") from None
    for path, text in files.items():
        write_text(path, text)
    return list(files)
