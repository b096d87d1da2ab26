"""Control laws (docs/control-laws.md): the families' bases, the law as a constraint of the NLP,
checks that hold by construction, the fit of a law to a lap, and the messages of bad laws."""

from __future__ import annotations

import numpy as np
import pytest
from click.testing import CliRunner

from tests.conftest import quickstart_config

C2_REAR = """
[[devices]]
name = "rear_wing"
plugin = "tilt_rear_wing"
aoa = "active"
tilt = "off"
{law}
"""


def _family(name, **config):
    from aerokit import VarSpec
    from aerokit.plugins import control_laws as cl

    cls = {"table": cl.TableLaw, "linear": cl.LinearLaw, "quadratic": cl.QuadraticLaw, "constant": cl.ConstantLaw}[name]
    return cls(config=cls.Config(**config), control=VarSpec(name="aoa", unit="deg", lower=0.0, upper=30.0,
                                                             initial=8.0))


def test_the_table_basis_sums_to_one_and_a_flat_table_commands_its_value():
    from aerokit.core.contract.laws import basis_matrix

    law = _family("table", inputs=("vx", "ay"), knots=(5, 4), ranges=((20.0, 60.0), (-15.0, 15.0)))
    rng = np.random.default_rng(1)
    sig = {"vx": rng.uniform(0.0, 80.0, 200), "ay": rng.uniform(-20.0, 20.0, 200)}  # inside and outside the ranges
    B = basis_matrix(law, sig)
    assert B.shape == (200, 20) and np.allclose(B.sum(axis=1), 1.0) and B.min() >= -1e-12
    assert np.allclose(B @ np.full(20, 7.5), 7.5)  # partition of unity: a table of 7.5 commands 7.5 everywhere


def test_a_linear_law_is_its_formula():
    from aerokit.core.contract.laws import SIGNALS, basis_matrix

    law = _family("linear", inputs=("vx^2", "ax", "ay"))
    sig = {"vx": np.array([30.0, 50.0]), "ax": np.array([-9.81, 0.0]), "ay": np.array([0.0, 19.62])}
    w = np.array([8.0, 2.0, -3.0, 0.5])
    u = basis_matrix(law, sig) @ w
    vref, g = SIGNALS["vx"][1], SIGNALS["ax"][1]
    assert u == pytest.approx(8.0 + 2.0 * (sig["vx"] / vref) ** 2 - 3.0 * sig["ax"] / g + 0.5 * sig["ay"] / g)
    assert len(_family("quadratic", inputs=("vx", "ay")).coefficients()) == 6  # 1, x, y, x^2, xy, y^2


def test_no_law_and_the_schedule_build_the_same_nlp_and_a_law_adds_its_weights_and_rows(tmp_path, session_plugins):
    from aerokit.core.ocp.build import build_problem

    probs = {}
    for name, law in (("none", ""), ("schedule", 'law = { form = "schedule" }'),
                      ("linear", 'law = { form = "linear", inputs = ["vx^2", "ax", "ay"] }')):
        cfg = quickstart_config(tmp_path, session_plugins, name, C2_REAR.format(law=law), step=40.0)
        probs[name] = build_problem(cfg, session_plugins)
    a, b, c = probs["none"], probs["schedule"], probs["linear"]
    assert (a.n_w, a.n_g) == (b.n_w, b.n_g)
    assert c.n_w == a.n_w + 4  # four weights
    assert c.n_g == a.n_g + a.layout.N  # the law once per interval


@pytest.mark.slow
def test_a_constant_law_is_the_static_wing_and_the_schedule_is_the_open_loop_lap(tmp_path, session_plugins):
    import aerokit

    step = 25.0
    runs = {}
    for name, body in (("c1", ""), ("constant", C2_REAR.format(law='law = { form = "constant" }')),
                       ("open", C2_REAR.format(law="")), ("schedule", C2_REAR.format(law='law = { form = "schedule" }'))):
        cfg = quickstart_config(tmp_path, session_plugins, name, body, step=step)
        runs[name] = aerokit.solve(cfg)
        assert runs[name].success, name
    assert runs["constant"].laptime == pytest.approx(runs["c1"].laptime, abs=1e-3)  # by construction, to 1 ms
    assert runs["constant"].parameter("rear_wing.law.aoa.c0").value == pytest.approx(
        runs["c1"].parameter("rear_wing.angle").value, abs=0.05)
    assert runs["schedule"].laptime == pytest.approx(runs["open"].laptime, abs=1e-6)
    assert runs["open"].laptime < runs["c1"].laptime


@pytest.mark.slow
def test_law_fit_writes_a_fragment_a_run_extends_and_the_law_is_met_along_the_lap(tmp_path, session_plugins):
    import aerokit
    from aerokit.cli import cli

    open_cfg = quickstart_config(tmp_path, session_plugins, "open", C2_REAR.format(law=""), step=25.0)
    open_lap = aerokit.solve(open_cfg)
    src = tmp_path / "open.h5"
    open_lap.save(src)
    law = tmp_path / "law.toml"
    res = CliRunner().invoke(cli, ["law", "fit", str(src), "--device", "rear_wing", "--form", "linear",
                                   "--inputs", "vx^2,ax", "-o", str(law)])
    assert res.exit_code == 0, res.output
    assert "error rms" in res.output and 'form = "linear"' in law.read_text()
    run = tmp_path / "closed.toml"
    run.write_text(f'extends = ["{(tmp_path / "open.toml").as_posix()}", "{law.as_posix()}"]\n')
    closed = aerokit.solve(run)
    assert closed.success
    assert open_lap.laptime - 1e-4 <= closed.laptime  # a law is a restriction of the free schedule
    from aerokit.core.contract.laws import basis_matrix
    from aerokit.plugins.control_laws import LinearConfig, LinearLaw
    from aerokit import VarSpec

    fam = LinearLaw(config=LinearConfig(inputs=("vx^2", "ax")), control=VarSpec(name="aoa", unit="deg"))
    w = [closed.parameter(f"rear_wing.law.aoa.{c.name}").value for c in fam.coefficients()]
    B = basis_matrix(fam, {"vx": np.asarray(closed["vx"]), "ax": np.asarray(closed["ax"])})
    u = np.asarray(closed["rear_wing.aoa"])
    mid = np.arange(0, u.size, 3)  # the first collocation point of each interval, where the law holds
    assert np.max(np.abs(B[mid] @ w - u[mid])) < 1e-3  # deg


@pytest.mark.parametrize("law, words", [
    ('law = { form = "pid" }', ["devices.rear_wing.law.form", "unknown law plugin 'pid'", "table"]),
    ('law = { form = "table", inputs = ["speed"], knots = [4] }', ["devices.rear_wing.law.inputs", "unknown signal",
                                                                     "vx, ax, ay, yaw_rate, steer"]),
    ('law = { form = "table", inputs = ["vx"], knots = [1] }', ["knots", "2 to 12"]),
    ('law = { form = "linear", inputs = ["vx"], controls = ["flap"] }', ["devices.rear_wing.law.controls", "flap",
                                                                          "its controls: aoa"]),
    ('law = { form = "linear", inputs = ["vx"], coefficients = { aoa = [1.0] } }', ["coefficients.aoa", "2 weights"]),
    ('law = { form = "linear", inputs = ["vx"], fixed = true }', ["fixed = true", "missing: aoa"]),
    ("law = 3", ["devices.rear_wing.law", "must be a table"]),
])
def test_a_bad_law_is_a_configuration_error_naming_the_key(tmp_path, session_plugins, law, words):
    from aerokit.cli import cli

    path = tmp_path / "bad.toml"
    from tests.conftest import CONFIGS

    path.write_text(f'extends = "{(CONFIGS / "quickstart.toml").as_posix()}"\n[grid]\nstep = 40.0\n'
                    + C2_REAR.format(law=law), encoding="utf-8")
    res = CliRunner().invoke(cli, ["check", str(path)])
    assert res.exit_code == 2, res.output
    for w in words:
        assert w in res.output, (w, res.output)
    assert "Traceback" not in res.output


@pytest.mark.parametrize("args, words", [
    (["--device", "diffuser"], ["--device", "no device 'diffuser'", "front_wing, rear_wing"]),
    (["--device", "rear_wing"], ["--device", "rear_wing has no controls"]),
    (["--device", "rear_wing", "--form", "pid"], ["law.form", "unknown law plugin 'pid'"]),
    (["--device", "rear_wing", "--inputs", "speed"], ["unknown signal 'speed'", "vx, ax, ay, yaw_rate, steer"]),
    (["--device", "rear_wing", "--form", "linear", "--knots", "4"], ["--knots", "only a table law"]),
    (["--device", "rear_wing", "--knots", "4,x"], ["--knots", "whole numbers"]),
])
def test_law_fit_refuses_what_it_cannot_fit_naming_the_option(quick_result, tmp_path, args, words):
    from aerokit.cli import cli

    src = tmp_path / "c1.h5"
    quick_result.save(src)
    out = tmp_path / "law.toml"
    res = CliRunner().invoke(cli, ["law", "fit", str(src), *args, "-o", str(out)])
    assert res.exit_code == 2, res.output
    for w in words:
        assert w in res.output, (w, res.output)
    assert "Traceback" not in res.output and not out.exists()


def test_a_law_on_a_static_device_says_there_is_nothing_to_command(tmp_path):
    from aerokit.cli import cli
    from tests.conftest import CONFIGS

    path = tmp_path / "static.toml"
    path.write_text(f'extends = "{(CONFIGS / "quickstart.toml").as_posix()}"\n[grid]\nstep = 40.0\n'
                    '[[devices]]\nname = "rear_wing"\nplugin = "static_wing"\nelements = ["RW"]\nangle = 8.0\n'
                    'law = { form = "constant" }\n', encoding="utf-8")
    res = CliRunner().invoke(cli, ["check", str(path)])
    assert res.exit_code == 2 and "devices.rear_wing.law" in res.output and "no controls" in res.output, res.output
