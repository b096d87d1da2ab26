"""Every plugin mistake is refused before any solve: exit code 2, no traceback, no result file, and
a message that names the plugin, its distribution and version, the method and what was expected.

Each case is a fake distribution ``aerokit-bad 1.0`` (a ``*.dist-info`` on ``sys.path``, as
tests/cli/test_bad_inputs.py installs them) whose module ``bad_plugin`` registers one component
with one mistake, used by a small run configuration through ``aerokit check`` and ``aerokit
run`` as a user meets it; the component cases also go through ``aerokit.testing``, which runs
the same checks. The table of mistakes in docs/plugins.md is generated from these cases:

    python -m tests.plugins.plugin_mistakes_doc --write
"""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from aerokit.cli import cli
from tests.cli.test_bad_inputs import installed
from tests.conftest import CAR

DIST = {"aerokit-bad": {"bad_plugin": ("bad_plugin", None)}}
HEAD = '''import math

import attrs
import casadi as ca
import numpy as np

from aerokit import (AeroCoefficients, Constraint, Device, Output, ParamSpec, Powertrain, TrackSource, Tyre,
                     VarSpec, hookimpl)
from aerokit.config import Param, field, gt
'''
DEVICE = HEAD + '''

@attrs.frozen(kw_only=True)
class WingConfig:
{config}


class Wing(Device):
    Config = WingConfig
    summary = "a rear wing with one mistake"

    def parameters(self):
{parameters}

    def aero(self, values):
{aero}
{extra}

@hookimpl
def aerokit_register_devices(registry):
    registry.add_device("bad_wing", Wing)
'''
GOOD_CONFIG = '    angle: Param = field(unit="deg", range=(0.0, 30.0), doc="wing angle")'
GOOD_PARAMETERS = '        return (self.config.angle.spec("angle", "deg", (0.0, 30.0)),)'
GOOD_AERO = ('        a = values["angle"]\n'
             '        return AeroCoefficients(CD=0.002 * a, CL_rear=-0.01 * a, CL_left=-0.005 * a, CL_right=-0.005 * a)')


def device(config=GOOD_CONFIG, parameters=GOOD_PARAMETERS, aero=GOOD_AERO, extra=""):
    return DEVICE.format(config=config, parameters=parameters, aero=aero, extra=extra)


RUN = f'''extends = "{CAR.as_posix()}"
[track]
name = "circle-60"
[grid]
step = 30.0
'''
WING_RUN = RUN + '[[devices]]\nname = "rear_wing"\nplugin = "bad_wing"\nangle = {angle}\n'
FIXED = WING_RUN.format(angle="8.0")
OPTIMISED = WING_RUN.format(angle="{ optimise = true, value = 8.0 }")
WHO = ["plugin 'bad_plugin' (distribution aerokit-bad 1.0)", "device 'bad_wing'", "rear_wing"]



def built_in_with(kind: str, base: str, name: str, body: str) -> str:
    """A plugin module registering a built-in ``base`` of ``kind`` as ``name``, ``body`` added to its class."""
    module = {"powertrain": "electric_4wd", "tyre": "pacejka96"}[kind]
    return HEAD + f"""
from aerokit.plugins.{module} import {base}


class Broken({base}):
    summary = "the built-in {module} with one mistake"
{body}

@hookimpl
def aerokit_register_{kind}s(registry):
    registry.add_{kind}("{name}", Broken)
"""


def car_with(old: str, new: str) -> str:
    """The study's car file, one line changed (a table naming another plugin replaces the inherited one)."""
    text = CAR.read_text().replace(old, new)
    text = text.replace('map = "../aero/', f'map = "{(CAR.parent.parent / "aero").as_posix()}/')
    return RUN.replace(f'extends = "{CAR.as_posix()}"\n', text)


ENGINE_RUN = car_with('plugin = "electric_4wd"', 'plugin = "bad_engine"')
TYRE_RUN = car_with('plugin = "pacejka96"', 'plugin = "bad_tyre"')
TRACKS = HEAD + '''
from aerokit.plugins.generated_tracks import GeneratedTracks


class Tracks(GeneratedTracks):
    def open(self, ref, search_path, *, smoothing):
        track = super().open(ref, search_path, smoothing=smoothing)
{body}
        return track


@hookimpl
def aerokit_register_tracks(registry):
    registry.add_track_source("bad_tracks", Tracks())
'''
TRACK_RUN = RUN.replace('name = "circle-60"', 'name = "circle-60"\nsource = "bad_tracks"')

# (id, the plugin module, the run configuration, fragments of the message); every case exits with 2
MISTAKES = [
    ("aero() returns a dict", device(aero='        return {"CD": 0.002 * values["angle"]}'), FIXED,
     [*WHO, "aero(values): returned a dict; expected an aerokit.AeroCoefficients"]),
    ("aero() gives a 2x1 vector as a coefficient",
     device(aero='        a = values["angle"]\n        return AeroCoefficients(CD=ca.vertcat(0.002 * a, 0.001 * a))'),
     FIXED, [*WHO, "CD a 2x1 CasADi SX", "expected each a scalar"]),
    ("aero() gives a numpy array as a coefficient",
     device(aero='        return AeroCoefficients(CD=0.002 * values["angle"], CL_rear=np.array([-0.05]))'),
     FIXED, [*WHO, "CL_rear a numpy array of shape (1,)", "expected each a scalar"]),
    ("an optimised design parameter without bounds (the solve went to 689.8 deg)",
     device(config='    angle: Param = field(unit="deg", doc="wing angle")',
            parameters='        a = self.config.angle\n'
                       '        return (ParamSpec(name="angle", unit="deg", value=a.value, optimise=a.optimise),)'),
     OPTIMISED, [*WHO, "parameters(): 'angle' is optimised within [-inf, inf] deg; expected finite bounds",
                 "field(range=(low, high))"]),
    ("a design parameter without a unit",
     device(parameters='        return (self.config.angle.spec("angle", "", (0.0, 30.0)),)'), FIXED,
     [*WHO, "parameters(): 'angle' has no unit"]),
    ("a Config field declared with plain attrs.field",
     device(config=GOOD_CONFIG + '\n    drag_factor: float = attrs.field(default=1.0)',
            aero=GOOD_AERO.replace("CD=0.002 * a", "CD=0.002 * a * self.config.drag_factor")), FIXED,
     [*WHO, "Config field 'drag_factor': declared without aerokit.config.field (no unit, no doc)"]),
    ("a Config field without a doc", device(config='    angle: Param = field(unit="deg", range=(0.0, 30.0))'), FIXED,
     [*WHO, "Config field 'angle': no doc"]),
    ("a control without finite bounds",
     device(extra='\n    def controls(self):\n        return (VarSpec(name="flap", unit="-", lower=0.0),)\n'),
     FIXED, [*WHO, "controls(): 'flap' is a control within [0, inf] -; expected finite bounds"]),
    ("a control and a parameter of one name",
     device(extra='\n    def controls(self):\n'
                  '        return (VarSpec(name="angle", unit="deg", lower=0.0, upper=30.0),)\n'),
     FIXED, [*WHO, "controls(), parameters() and states(): 'angle' is both a control and a parameter"]),
    ("aero() uses a symbol that is not its input",
     device(aero='        return AeroCoefficients(CD=0.002 * ca.SX.sym("angle"))'), FIXED,
     [*WHO, "aero(values): uses symbols that are not its inputs", "angle"]),
    ("aero() is NaN at a bound",
     device(aero='        return AeroCoefficients(CD=0.01 * ca.log(values["angle"]))'),
     WING_RUN.format(angle="{ optimise = true, min = 0.0, max = 10.0, value = 5.0 }"),
     [*WHO, "aero(values): NaN or infinite value at {angle = 0}"]),
    ("aero() raises", device(aero='        return AeroCoefficients(CD=values["aoa"])'), FIXED,
     [*WHO, "aero(values): raised KeyError: 'aoa' (at ", "bad_plugin.py:"]),
    ("an output without a unit",
     device(extra='\n    def outputs(self, values, point):\n'
                  '        return (Output(name="drag", expr=0.002 * values["angle"] * point.vx ** 2, unit=""),)\n'),
     FIXED, [*WHO, "outputs(values, point): output 'drag' has no unit"]),
    ("force_height() returns an expression",
     device(extra='\n    def force_height(self):\n        return ca.SX.sym("h")\n'), FIXED,
     [*WHO, "force_height(): returned SX(h)", "expected a height in m, a finite number >= 0"]),
    ("the constructor raises something other than ValueError",
     device(extra='\n    def __init__(self, *, name, config, context):\n'
                  '        super().__init__(name=name, config=config, context=context)\n'
                  '        self.lift = context.aero_map.element("RW").polynomials["CL_total"]\n'), FIXED,
     [*WHO, "__init__(name, config, context): raised KeyError: 'CL_total'", "bad_plugin.py:"]),
    ("wheel_torques() returns three torques",
     built_in_with("powertrain", "Electric4WD", "bad_engine", body='\n    def wheel_torques(self, values):\n        return super().wheel_torques(values)[:3]\n'),
     ENGINE_RUN, ["plugin 'bad_plugin' (distribution aerokit-bad 1.0)", "powertrain 'bad_engine'",
                  "wheel_torques(values): returned a tuple of 3; expected four scalar expressions"]),
    ("guess_controls() misses a control",
     built_in_with("powertrain", "Electric4WD", "bad_engine", body='\n    def guess_controls(self, total_torque, params):\n'
                            '        return {"Te": super().guess_controls(total_torque, params)["Te"]}\n'),
     ENGINE_RUN, ["powertrain 'bad_engine'", "guess_controls(total_torque, params): has no 'Tb'"]),
    ("a constraint's homotopy narrower than its bounds",
     device(extra='\n    def constraints(self, values, point):\n'
                  '        return (Constraint(name="downforce", expr=0.01 * values["angle"], upper=1.0,\n'
                  '                           homotopy=((-math.inf, 0.5),)),)\n'),
     FIXED, [*WHO, "constraints(values, point): 'downforce' has the relaxed stage (-inf, 0.5) in its homotopy",
             "expected a tuple of at most 4 (lower, upper) pairs of numbers, each at least as wide as the "
             "constraint's own bounds [-inf, 1]"]),
    ("a tyre's forces() returns one force",
     built_in_with("tyre", "Pacejka96", "bad_tyre", body='\n    def forces(self, slip_ratio, slip_angle, fz):\n'
                      '        return super().forces(slip_ratio, slip_angle, fz)[0]\n'),
     TYRE_RUN, ["plugin 'bad_plugin' (distribution aerokit-bad 1.0)", "tyre 'bad_tyre'",
                "forces(slip_ratio, slip_angle, fz): returned a 1x1 CasADi SX; expected a tuple (Fx, Fy)"]),
    ("a track source's track has a width of zero",
     TRACKS.format(body='        if track is not None:\n            track.width_left = lambda s: 0.0 * s\n'),
     TRACK_RUN, ["plugin 'bad_plugin' (distribution aerokit-bad 1.0)", "track source 'bad_tracks'",
                 "width_left(s): returned values from 0 to 0 for s of shape (64,); expected finite "
                 "numbers of the same shape, all > 0 (m)"]),
]


# --- component states: an active rear wing whose actuator heats (a device state), one mistake each ---

HOT = HEAD.replace("VarSpec, hookimpl)", "VarSpec, StateSpec, hookimpl)") + '''

@attrs.frozen(kw_only=True)
class HotWingConfig:
    pass


class HotWing(Device):
    Config = HotWingConfig
    summary = "an active rear wing whose actuator heats, with one mistake"

    def controls(self):
        return (VarSpec(name="angle", unit="deg", lower=0.0, upper=30.0, scale=10.0, rate_limit=60.0),)

    def states(self):
{states}

    def state_rates(self, values, point):
{rates}

    def aero(self, values):
        a = values["angle"]
        return AeroCoefficients(CD=0.002 * a, CL_rear=-0.01 * a)

@hookimpl
def aerokit_register_devices(registry):
    registry.add_device("hot_wing", HotWing)
'''
HOT_STATE = 'StateSpec(name="temperature", unit="K", lower=0.0, upper=80.0, scale=20.0)'
GOOD_RATES = '        return {"temperature": 1e-3 * values["angle"] ** 2 - values["temperature"] / 30.0}'


def hot_wing(states=f"        return ({HOT_STATE},)", rates=GOOD_RATES):
    return HOT.format(states=states, rates=rates)


def hot_state(**changes):
    """The wing's state with some of its fields changed (a keyword of None drops the field)."""
    fields = {"name": '"temperature"', "unit": '"K"', "lower": "0.0", "upper": "80.0", "scale": "20.0", **changes}
    return "        return (StateSpec(" + ", ".join(f"{k}={v}" for k, v in fields.items() if v is not None) + "),)"


HOT_RUN = RUN + '[[devices]]\nname = "rear_wing"\nplugin = "hot_wing"\n'
HOT_WHO = ["plugin 'bad_plugin' (distribution aerokit-bad 1.0)", "device 'hot_wing'", "rear_wing"]
RATES = "state_rates(values, point)"
ENGINE_STATE = '''
    def states(self):
        return (StateSpec(name="vx", unit="K", lower=0.0, upper=80.0, scale=20.0),)

    def state_rates(self, values, wheel_speeds):
        return {"vx": -values["vx"] / 30.0}
'''
STATE_MISTAKES = [
    ("state_rates() returns a list", hot_wing(rates=GOOD_RATES.replace("{\"temperature\": ", "[").replace("30.0}", "30.0]")),
     HOT_RUN, [*HOT_WHO, f"{RATES}: returned a list", "expected a dict of a rate (d/dt, per second) for each state"]),
    ("a rate uses a symbol that is not its input",
     hot_wing(rates='        return {"temperature": (ca.SX.sym("T_air") - values["temperature"]) / 30.0}'), HOT_RUN,
     [*HOT_WHO, f"{RATES}: uses symbols that are not its inputs", "T_air"]),
    ("state_rates() raises", hot_wing(rates='        return {"temperature": values["temp"]}'), HOT_RUN,
     [*HOT_WHO, f"{RATES}: raised KeyError: 'temp' (at ", "bad_plugin.py:"]),
    ("a rate of two elements",
     hot_wing(rates='        t = values["temperature"]\n        return {"temperature": ca.vertcat(-t, -t)}'), HOT_RUN,
     [*HOT_WHO, f"{RATES}: the rate of 'temperature' is a 2x1 CasADi SX", "expected a scalar expression"]),
    ("a rate that is a numeric array", hot_wing(rates='        return {"temperature": np.array([2.5])}'), HOT_RUN,
     [*HOT_WHO, f"{RATES}: the rate of 'temperature' is a numpy array of shape (1,)"]),
    ("a rate for a state that does not exist",
     hot_wing(rates=GOOD_RATES.replace("30.0}", "30.0, \"pressure\": 0.0}")), HOT_RUN,
     [*HOT_WHO, f"{RATES}: has rates for 'pressure', which is not one of its states (temperature)"]),
    ("a rate missing", hot_wing(rates="        return {}"), HOT_RUN,
     [*HOT_WHO, f"{RATES}: has no rate for state 'temperature'"]),
    ("a rate with an infinite derivative at a bound",
     hot_wing(rates='        return {"temperature": 1e-3 * values["angle"] ** 2 - ca.sqrt(values["temperature"])}'),
     HOT_RUN, [*HOT_WHO, f"{RATES}: NaN or infinite derivative at {{angle = 0, temperature = 0, s = 100"]),
    ("a rate that is NaN inside the bounds",
     hot_wing(rates='        return {"temperature": ca.log(values["temperature"] - 50.0)}'), HOT_RUN,
     [*HOT_WHO, f"{RATES}: NaN or infinite value at {{angle = 0, temperature = 0"]),
    ("states() returns a StateSpec, not a sequence", hot_wing(states=f"        return {HOT_STATE}"), HOT_RUN,
     [*HOT_WHO, "states(): returned a StateSpec", "expected a sequence of aerokit.StateSpec"]),
    ("a state without a unit", hot_wing(states=hot_state(unit='""')), HOT_RUN,
     [*HOT_WHO, "states(): 'temperature' has no unit"]),
    ("a dot in a state's name", hot_wing(states=hot_state(name='"actuator.temperature"'),
                                        rates=GOOD_RATES.replace('"temperature":', '"actuator.temperature":')),
     HOT_RUN, [*HOT_WHO, "states(): 'actuator.temperature' has a dot in its name"]),
    ("a state without a scale (or bounds)", hot_wing(states=hot_state(lower=None, upper=None, scale=None)), HOT_RUN,
     [*HOT_WHO, "states(): raised TypeError: StateSpec.__init__() missing 1 required keyword-only argument: "
                "'scale' (at ", "bad_plugin.py:"]),
    ("a state of scale 0", hot_wing(states=hot_state(scale="0.0")), HOT_RUN,
     [*HOT_WHO, "states(): raised ValueError: scale of 'temperature' must be > 0"]),
    ("a state with inverted bounds", hot_wing(states=hot_state(lower="80.0", upper="0.0")), HOT_RUN,
     [*HOT_WHO, "states(): raised ValueError: bounds of temperature are inverted: lower 80.0 > upper 0.0"]),
    ("a free state that starts outside its bounds", hot_wing(states=hot_state(closure='"free"', start="-10.0")),
     HOT_RUN, [*HOT_WHO, "states(): raised ValueError: start value -10.0 of temperature lies outside its bounds"]),
    ("a state with an unknown closure", hot_wing(states=hot_state(closure='"periodical"')), HOT_RUN,
     [*HOT_WHO, "states(): raised ValueError: closure of 'temperature' must be one of 'periodic', 'free' "
                "(got 'periodical')"]),
    ("a state named like the component's own control",
     hot_wing(states=hot_state(name='"angle"'), rates='        return {"angle": -values["angle"] / 30.0}'), HOT_RUN,
     [*HOT_WHO, "controls(), parameters() and states(): 'angle' is both a control and a state"]),
    ("a powertrain state named like a chassis state",
     built_in_with("powertrain", "Electric4WD", "bad_engine", body=ENGINE_STATE).replace(
         "VarSpec, hookimpl)", "VarSpec, StateSpec, hookimpl)"),
     ENGINE_RUN, ["plugin 'bad_plugin' (distribution aerokit-bad 1.0)", "powertrain 'bad_engine'",
                  "controls(), parameters() and states(): 'vx' is also the chassis's state vx (longitudinal speed)"]),
]
MISTAKES += STATE_MISTAKES

def invoke(folder, source, config, *args, env=None):
    """``aerokit ARGS CONFIG`` with ``config`` written into ``folder`` and ``source`` installed."""
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "run.toml"
    path.write_text(config)
    with installed(folder / "site", {"aerokit-bad": {"bad_plugin": ("bad_plugin", source)}}):
        return CliRunner().invoke(cli, [*args, str(path)], env=env)


@pytest.mark.parametrize("case, source, config, expected", MISTAKES, ids=[m[0] for m in MISTAKES])
def test_a_plugin_mistake_is_refused_before_the_solve(tmp_path, case, source, config, expected):
    res = invoke(tmp_path / "check", source, config, "check")
    assert res.exit_code == 2, res.output
    assert "Traceback" not in res.output and "internal error" not in res.output
    flat = " ".join(res.output.split())
    for frag in expected:
        assert frag in flat, (frag, res.output)
    # `aerokit run` says the same and writes nothing: the components are checked before IPOPT starts
    result = tmp_path / "out.h5"
    res = invoke(tmp_path / "run", source, config, "run", "-q", "-o", str(result))
    assert res.exit_code == 2, res.output
    assert expected[-1] in " ".join(res.output.split()) and "iter" not in res.output
    assert not result.exists() and not list(tmp_path.rglob("*.h5"))


# --- the same checks through aerokit.testing (one implementation, two callers) --------------------

class _Recorder:
    """Stands in for the registry: what a plugin's hook registers."""

    def __init__(self):
        self.added = {}

    def __getattr__(self, name):
        if name.startswith("add_"):
            return lambda key, obj: self.added.setdefault(name.removeprefix("add_"), obj)
        raise AttributeError(name)


IDENTITY = {*WHO, *HOT_WHO, "plugin 'bad_plugin' (distribution aerokit-bad 1.0)", "powertrain 'bad_engine'", "tyre 'bad_tyre'",
            "track source 'bad_tracks'"}


def _registered(tmp_path, source):
    """The one component (kind, class or source) that module ``source`` registers."""
    import importlib.util

    path = tmp_path / "bad_plugin.py"
    path.write_text(source)
    spec = importlib.util.spec_from_file_location("bad_plugin_under_test", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    rec = _Recorder()
    for hook in ("aerokit_register_devices", "aerokit_register_tyres", "aerokit_register_powertrains",
                 "aerokit_register_tracks"):
        if hasattr(mod, hook):
            getattr(mod, hook)(rec)
    ((kind, obj),) = rec.added.items()
    return kind, obj


@pytest.mark.parametrize("case, source, config, expected", MISTAKES, ids=[m[0] for m in MISTAKES])
def test_aerokit_testing_finds_the_same_mistake(tmp_path, case, source, config, expected):
    import tomllib

    from aerokit.testing import ContractError, check_device, check_powertrain, check_track_source, check_tyre

    kind, obj = _registered(tmp_path, source)
    data = tomllib.loads(config.replace(f'extends = "{CAR.as_posix()}"\n', ""))
    table = {"device": lambda: data["devices"][0], "tyre": lambda: data["tyre"],
             "powertrain": lambda: data["powertrain"], "track_source": dict}[kind]()
    table = {k: v for k, v in table.items() if k not in ("name", "plugin")}
    with pytest.raises(ContractError) as err:
        if kind == "track_source":
            check_track_source(obj, data["track"]["name"])
        else:
            {"device": check_device, "tyre": check_tyre, "powertrain": check_powertrain}[kind](obj, table)
    for frag in expected:
        if frag not in IDENTITY:  # the problem as the host words it; the plugin is named by its class here
            assert frag in " ".join(str(err.value).split()), (frag, str(err.value))


# --- registration: a hook that raises registers nothing, and says where it raised ------------------

RAISES = '''from aerokit import hookimpl
from aerokit.plugins.static_wing import StaticWing


@hookimpl
def aerokit_register_devices(registry):
    registry.add_device("half_wing", StaticWing)
    raise RuntimeError("the second wing is not ready")
'''
HALF_WING = RUN + '[[devices]]\nname = "rear_wing"\nplugin = "half_wing"\nelements = ["RW"]\nangle = 8.0\n'
REGISTRATION = ("a registration hook that raises after registering a device", RAISES, HALF_WING,
                ["warning: plugin bad_plugin from aerokit-bad 1.0 was not loaded: aerokit_register_devices failed: "
                 "RuntimeError: the second wing is not ready (at ", "bad_plugin.py:8); nothing the plugin registered "
                 "is kept", "devices.rear_wing.plugin: unknown device plugin 'half_wing'",
                 "bad_plugin from aerokit-bad 1.0 failed to load (see the warning above) and may be the plugin that "
                 "registers 'half_wing'"])


def test_a_hook_that_raises_registers_nothing_and_says_where(tmp_path):
    _, source, config, expected = REGISTRATION
    res = invoke(tmp_path / "check", source, config, "check")
    assert res.exit_code == 2, res.output
    flat = " ".join(res.output.split())
    for frag in expected:
        assert frag in flat, (frag, res.output)
    assert "Traceback" not in res.output
    with installed(tmp_path / "listed", {"aerokit-bad": {"bad_plugin": ("bad_plugin", source)}}):
        listed = CliRunner().invoke(cli, ["plugins", "--json"])
    data = json.loads(listed.output)
    assert "half_wing" not in [c["name"] for c in data["components"]]
    assert "bad_plugin" not in [p["name"] for p in data["plugins"]]
    (failure,) = [f for f in data["failures"] if f["name"] == "bad_plugin"]
    assert "bad_plugin.py:8" in failure["error"]
    # AEROKIT_DEBUG=1 adds the whole traceback to the warning
    debug = invoke(tmp_path / "debug", source, config, "check", env={"AEROKIT_DEBUG": "1"})
    assert debug.exit_code == 2
    assert "Traceback (most recent call last)" in debug.output and 'raise RuntimeError("the second wing' in debug.output


def test_the_table_of_mistakes_in_the_docs_is_current():
    from tests.plugins.plugin_mistakes_doc import current, table

    assert current() == table(), "regenerate it: python -m tests.plugins.plugin_mistakes_doc --write"


@pytest.mark.parametrize("source, error", [
    ("import math\n\nimport no_such_dependency_of_aerokit\n",
     "failed to import bad_plugin: ModuleNotFoundError: No module named 'no_such_dependency_of_aerokit' (at "),
    ("import math\n\ndef broken(:\n", "failed to import bad_plugin: SyntaxError: ")])
def test_a_plugin_that_fails_to_import_says_where(tmp_path, source, error):
    with installed(tmp_path, {"aerokit-bad": {"bad_plugin": ("bad_plugin", source)}}):
        res = CliRunner().invoke(cli, ["plugins", "--json"])
    (failure,) = [f for f in json.loads(res.output)["failures"] if f["name"] == "bad_plugin"]
    assert error in failure["error"] and f"{tmp_path / 'bad_plugin.py'}:3)" in failure["error"]


@pytest.mark.parametrize("api, loads, error", [
    (1, True, ""), (2, True, ""), (3, True, ""),
    (4, False, "needs aerokit's plugin API 4; this aerokit ("),
    ("2", False, "declares AEROKIT_PLUGIN_API = '2'; this aerokit (")])
def test_a_plugin_declares_the_api_it_needs(tmp_path, api, loads, error):
    """API 3 keeps everything of 2, and 2 of 1; a plugin that needs a newer one is not loaded, and says what to upgrade."""
    source = f"AEROKIT_PLUGIN_API = {api!r}\n" + RAISES.replace(
        '    raise RuntimeError("the second wing is not ready")\n', "")
    with installed(tmp_path, {"aerokit-bad": {"bad_plugin": ("bad_plugin", source)}}):
        res = CliRunner().invoke(cli, ["plugins", "--json"])
    data = json.loads(res.output)
    assert ("half_wing" in [c["name"] for c in data["components"]]) == loads
    failed = [f["error"] for f in data["failures"] if f["name"] == "bad_plugin"]
    if loads:
        assert not failed
    else:
        assert error in failed[0] and "provides API 1, 2 and 3" in failed[0], failed
