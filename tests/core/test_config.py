"""Configuration errors name the file, the key path and what is allowed, all at once."""

import pytest

from aerokit.core.config.load import load_config
from aerokit.core.contract.errors import ConfigError
from tests.conftest import CONFIGS, CAR, wings, write_config


def _problems(path, registry):
    with pytest.raises(ConfigError) as info:
        load_config(path, registry)
    return info.value.problems, str(info.value)


def test_shipped_configs_load(plugins):
    for path in [CONFIGS / "quickstart.toml", CONFIGS / "paper" / "c1.toml"]:
        cfg = load_config(path, plugins.registry)
        assert cfg.vehicle.mass == 1565.0
        assert cfg.tyre.plugin == "pacejka96"
        assert [d.name for d in cfg.devices] == ["front_wing", "rear_wing"]
        assert cfg.grid.step == 10.0 and cfg.grid.degree == 3
        assert cfg.solver.tol == 1e-6 and cfg.solver.constr_viol_tol == 1e-4


def test_c4_mumps_own_is_c4_with_only_mumps_s_ordering_changed(plugins):
    import attrs

    from aerokit.core.config.ipopt_options import for_ipopt

    c4 = load_config(CONFIGS / "paper" / "c4.toml", plugins.registry)
    own = load_config(CONFIGS / "paper" / "c4-mumps-own.toml", plugins.registry)
    assert for_ipopt(own.solver.options) == {**for_ipopt(c4.solver.options), "mumps_pivot_order": 7}
    assert attrs.evolve(own.solver, options=c4.solver.options) == c4.solver
    assert (own.vehicle, own.tyre, own.powertrain, own.devices, own.grid) == (c4.vehicle, c4.tyre, c4.powertrain,
                                                                             c4.devices, c4.grid)


def test_table_1_and_3_values_come_from_the_car_file(plugins):
    cfg = load_config(CONFIGS / "paper" / "c1.toml", plugins.registry)
    v, t = cfg.vehicle, cfg.tyre.config
    assert (v.wheelbase, v.track_width, v.h_cog, v.roll_stiffness, v.h_rw) == (2.786, 1.520, 0.5, 1.146e5, 1.28)
    assert (t.Fz0, t.mu0, t.PD2, t.Bx, t.Cx, t.Ex, t.By, t.Cy, t.Ey) == (4905, 1.41, -0.6, 6, 2.3, 0.9, 6, 2.5, 0.5)
    assert cfg.powertrain.config.gear_ratio == 7.252
    assert cfg.vehicle.steering.rate_limit == 0.1


def test_unknown_keys_and_bad_values_are_all_reported_with_file_and_path(tmp_path, plugins):
    path = write_config(tmp_path, """
[vehicle]
masss = 1500
[grid]
step = -1
degree = "three"
[track]
name = "quickstart"
""" + wings())
    problems, text = _problems(path, plugins.registry)
    assert any("run.toml: vehicle.masss: unknown key; allowed keys here:" in p and "mass" in p for p in problems)
    assert any("run.toml: grid.step: must be between 0.5 and 100" in p and "(got -1" in p for p in problems)
    assert any("grid.degree: must be an integer" in p for p in problems)
    assert len(problems) == 3
    assert "3 problems" in text


def test_problems_from_the_extended_file_name_that_file(tmp_path, plugins):
    base = tmp_path / "car.toml"
    base.write_text(CAR.read_text().replace("mass = 1565.0", "mass = -5.0"))
    base.write_text(base.read_text().replace('"../aero/', f'"{(CONFIGS / "aero").as_posix()}/'))
    run = tmp_path / "run.toml"
    run.write_text('extends = "car.toml"\n[track]\nname = "quickstart"\n' + wings())
    problems, _ = _problems(run, plugins.registry)
    assert any(p.startswith(f"{base.resolve()}: vehicle.mass: must be > 0") for p in problems), problems


def test_design_parameter_bounds(tmp_path, plugins):
    path = write_config(tmp_path, '[track]\nname = "quickstart"\n' + wings(
        "{ optimise = true, min = 8.0, max = 2.0, value = 5.0 }", "{ optimise = true, min = 0.0, max = 30.0 }")
        + "\n[powertrain]\ntorque_split = 1.5\n")
    problems, _ = _problems(path, plugins.registry)
    assert any("devices.front_wing.angle: bounds are inverted: min 8 > max 2" in p for p in problems)
    assert any("powertrain.torque_split.value: must be between 0 and 1" in p for p in problems)


def test_unknown_plugin_lists_available(tmp_path, plugins):
    path = write_config(tmp_path, '[track]\nname = "quickstart"\n[tyre]\nplugin = "magic"\n' + wings())
    problems, _ = _problems(path, plugins.registry)
    assert any("tyre.plugin: unknown tyre plugin 'magic'; available: pacejka96" in p for p in problems)


@pytest.mark.parametrize("text, message", [
    ("", "the file is empty"),
    ("this is = = not toml", "not valid TOML"),
])
def test_empty_or_invalid_files(tmp_path, plugins, text, message):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    problems, _ = _problems(path, plugins.registry)
    assert any(message in p and "bad.toml" in p for p in problems)


def test_missing_file(tmp_path, plugins):
    problems, _ = _problems(tmp_path / "nope.toml", plugins.registry)
    assert any("nope.toml: file not found" in p for p in problems)


def test_missing_required_field_says_what_it_is(tmp_path, plugins):
    body = CAR.read_text().replace("wheel_radius = 0.314           # m, R_w\n", "")
    body = body.replace('"../aero/', f'"{(CONFIGS / "aero").as_posix()}/')
    path = tmp_path / "car.toml"
    path.write_text(body + '\n[track]\nname = "quickstart"\n' + wings())
    problems, _ = _problems(path, plugins.registry)
    assert any("vehicle.wheel_radius: missing (required, wheel radius R_w, in m)" in p for p in problems)


def test_resolved_config_is_kept_as_toml(plugins):
    import tomllib

    cfg = load_config(CONFIGS / "paper" / "c1.toml", plugins.registry)
    data = tomllib.loads(cfg.text)
    assert data["vehicle"]["mass"] == 1565.0
    assert data["devices"][1]["elements"] == ["RW"]


def test_extending_a_config_adds_merges_or_replaces_devices_by_name(tmp_path, plugins):
    c1 = (CONFIGS / "paper" / "c1.toml").as_posix()
    path = tmp_path / "more.toml"
    path.write_text(f'''extends = ["{c1}"]

[[devices]]            # same name and plugin: merged (only the bound changes)
name = "rear_wing"
angle = {{ optimise = true, min = 2.0, max = 20.0, value = 8.0 }}

[[devices]]            # same name, another plugin: replaced
name = "front_wing"
plugin = "split_front_wing"
left = "active"
right = "active"

[[devices]]            # a new name: added
name = "extra"
plugin = "static_wing"
elements = ["RW"]
angle = 0.0
''')
    cfg = load_config(path, plugins.registry)
    by_name = {d.name: d for d in cfg.devices}
    assert list(by_name) == ["front_wing", "rear_wing", "extra"]
    assert by_name["front_wing"].plugin == "split_front_wing"
    assert by_name["rear_wing"].plugin == "static_wing" and by_name["rear_wing"].config.elements == ("RW",)
    assert (by_name["rear_wing"].config.angle.lower, by_name["rear_wing"].config.angle.upper) == (2.0, 20.0)


def test_extending_with_another_tyre_plugin_replaces_the_tyre_table(tmp_path, plugins):
    path = write_config(tmp_path, '[tyre]\nplugin = "pacejka96"\nmu0 = 1.2\n[track]\nname = "quickstart"\n' + wings())
    cfg = load_config(path, plugins.registry)
    assert cfg.tyre.config.mu0 == 1.2 and cfg.tyre.config.Bx == 6.0  # same plugin: merged with the car's
    assert cfg.tyre.config.limit_slip_to_peak is True


def test_a_device_problem_names_the_file_that_wrote_that_device(tmp_path, plugins):
    """Devices merge by name across files, and so do their origins: each problem names its own file."""
    write_config(tmp_path, '[track]\nname = "quickstart"\n' + wings().replace('["RW"]', '["RW"]\nflap = 1'),
                 "base.toml")
    (tmp_path / "run.toml").write_text('extends = "base.toml"\n[[devices]]\nname = "front_wing"\nangle = "steep"\n'
                                       '[[devices]]\nname = "third"\nplugin = "static_wing"\nelements = ["TW"]\n')
    with pytest.raises(ConfigError) as err:
        load_config(tmp_path / "run.toml", plugins.registry)
    by_key = {p.split(": ")[1]: p.split(": ")[0] for p in err.value.problems}
    assert by_key == {"devices.rear_wing.flap": str(tmp_path / "base.toml"), "devices.front_wing.angle": str(tmp_path / "run.toml"),
                      "devices.third.angle": str(tmp_path / "run.toml")}


def test_a_variant_is_derived_in_memory_and_validated_like_a_file(plugins):
    """with_value: a new configuration whose objects, data and TOML text agree; the original is untouched."""
    import tomllib

    cfg = load_config(CONFIGS / "quickstart.toml", plugins.registry)
    heavier = cfg.with_values({"vehicle.mass": 1600.0, "vehicle.sprung_mass": cfg.vehicle.sprung_mass + 35.0})
    heavier = heavier.with_value("devices.rear_wing.angle", 6.0)
    assert heavier.vehicle.mass == 1600.0 and cfg.vehicle.mass == 1565.0
    assert tomllib.loads(heavier.text)["vehicle"]["mass"] == 1600.0 == heavier.data["vehicle"]["mass"]
    rear = next(d for d in heavier.devices if d.name == "rear_wing")
    assert rear.config.angle.value == 6.0 and not rear.config.angle.optimise
    assert cfg.data["vehicle"]["mass"] == 1565.0  # the document of the original is not edited
    with pytest.raises(ConfigError) as info:
        cfg.with_value("vehicle.mass", 1600.0)  # the masses no longer add up: the same check as a file's
    assert any("mass (1600 kg) must equal sprung_mass" in p for p in info.value.problems)
    with pytest.raises(ConfigError) as info:
        cfg.with_value("grid.step", -1.0)
    assert any("grid.step" in p and "between 0.5 and 100" in p for p in info.value.problems)
    with pytest.raises(ConfigError, match="no device named 'flap'"):
        cfg.with_value("devices.flap.angle", 1.0)


def test_repair_reaches_the_data_and_the_perturbed_configurations(plugins, monkeypatch):
    """`run --repair --sensitivity ...`: the configurations perturbed for a sensitivity keep the repair,
    and they are derived in memory (no file is written for them)."""
    import pathlib
    import tempfile

    from aerokit.core.config.load import perturbed_configs

    cfg = load_config(CONFIGS / "quickstart.toml", plugins.registry)

    def no_files(*a, **k):
        raise AssertionError("a configuration variant went through a file")

    monkeypatch.setattr(pathlib.Path, "write_text", no_files)
    monkeypatch.setattr(tempfile, "TemporaryDirectory", no_files)
    cfg = cfg.with_value("track.repair", True)
    cfg = cfg.with_sensitivities(["vehicle.rolling_resistance"])
    assert cfg.track.repair and cfg.data["track"]["repair"] is True
    value, eps, plus, minus = perturbed_configs(cfg, "vehicle.rolling_resistance")
    assert plus.track.repair and minus.track.repair
    assert plus.vehicle.rolling_resistance == pytest.approx(value + eps)
    assert minus.vehicle.rolling_resistance == pytest.approx(value - eps)
    assert not plus.sensitivities  # a perturbed configuration asks for no sensitivities of its own


def test_a_file_extended_twice_is_read_once_and_merged_as_before(tmp_path, plugins, monkeypatch):
    """Each file is read once per load, however often it is extended; the merge, the origins
    and the list of files are what they were when each mention read the file again."""
    from aerokit.core.contract import datafiles

    write_config(tmp_path, '[track]\nname = "quickstart"\n' + wings(), "base.toml")
    (tmp_path / "mid.toml").write_text('extends = ["base.toml", "base.toml"]\n[vehicle]\nmass = "heavy"\n')
    (tmp_path / "run.toml").write_text('extends = ["base.toml", "mid.toml"]\n')
    reads: list[str] = []
    real = datafiles.read_text
    monkeypatch.setattr(datafiles, "read_text", lambda path, **kw: reads.append(str(path)) or real(path, **kw))
    problems, _ = _problems(tmp_path / "run.toml", plugins.registry)
    assert sorted(set(reads)) == sorted(reads) and len(reads) == 4  # each file once (the car's too)
    assert problems == [f"{tmp_path / 'mid.toml'}: vehicle.mass: must be a number (kg) (got 'heavy')"]


def test_origins_forget_a_table_replaced_by_a_value():
    from aerokit.core.config.origins import Origins

    o = Origins()
    o.set(("a",), "f1")
    o.set(("a", "b"), "f1")
    o.set(("a", "b", "c"), "f2")
    o.set(("ab",), "f3")
    assert sorted(o.under(("a",))) == ["f1", "f1", "f2"] and o.get(("a", "b", "c")) == "f2"
    copy = o.copy()
    o.drop(("a", "b"))
    assert o.under(("a",)) == ["f1"] and o.get(("ab",)) == "f3" and o.get(("a", "b")) is None
    assert copy.get(("a", "b", "c")) == "f2"  # a copy is its own
    o.setdefault(("a",), "f9")
    o.setdefault(("x",), "f9")
    assert (o.get(("a",)), o.get(("x",))) == ("f1", "f9")
