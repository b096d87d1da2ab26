"""Built-ins are found through the same entry points as third-party plugins."""

from importlib.metadata import entry_points

import pytest

from aerokit.core.contract.errors import PluginError
from aerokit.core.host.plugins import ENTRY_POINT_GROUP, make_plugin_manager

BUILTINS = {"static_wing", "split_front_wing", "tilt_rear_wing", "pacejka96", "electric_4wd", "csv_track",
            "generated_tracks", "ribbon_xml", "control_laws", "active_settings", "rear_steer", "torque_vectoring"}


def test_builtins_are_entry_points_of_aerokit():
    eps = {ep.name: ep for ep in entry_points(group=ENTRY_POINT_GROUP)}
    assert BUILTINS <= set(eps)
    for name in BUILTINS:
        assert eps[name].dist.metadata["Name"] == "aerokit"
        assert eps[name].value.startswith("aerokit.plugins.")


def test_every_builtin_registers_and_records_its_distribution(plugins):
    reg = plugins.registry
    own = {e.kind: set() for e in reg.entries()}
    for e in reg.entries():
        if e.distribution == "aerokit":
            own[e.kind].add(e.name)
            assert e.plugin in BUILTINS and e.version
    assert own["device"] == {"split_front_wing", "static_wing", "tilt_rear_wing", "active_brake_balance",
                             "active_torque_split", "active_roll_split", "rear_steer", "torque_vectoring"}
    assert own["tyre"] == {"pacejka96"}
    assert own["powertrain"] == {"electric_4wd"}
    assert own["track"] == {"csv_track", "generated", "ribbon_xml"}
    assert own["law"] == {"constant", "linear", "quadratic", "table"}
    assert not plugins.failures


def test_a_fresh_manager_each_call():
    a, b = make_plugin_manager(), make_plugin_manager()
    assert a.manager is not b.manager and a.registry is not b.registry


def test_disabling_a_plugin(monkeypatch):
    ps = make_plugin_manager(disabled=["static_wing"])
    assert "static_wing" not in ps.registry.names("device")
    monkeypatch.setenv("AEROKIT_DISABLE_PLUGINS", "pacejka96")
    ps = make_plugin_manager()
    assert "pacejka96" not in ps.registry.names("tyre")


def test_unknown_plugin_lists_the_available_ones(plugins):
    with pytest.raises(PluginError, match=r"unknown device plugin 'nope'; available: .*split_front_wing, static_wing, "
                                          r"tilt_rear_wing"):
        plugins.registry.get("device", "nope")


def test_two_plugins_claiming_one_name_is_an_error_naming_both():
    from aerokit import hookimpl
    from aerokit.plugins.static_wing import StaticWing

    class Twin:
        @hookimpl
        def aerokit_register_devices(self, registry):
            registry.add_device("static_wing", StaticWing)

    with pytest.raises(PluginError, match=r"two plugins claim the device name 'static_wing'.*static_wing.*twin"):
        make_plugin_manager(extra=[("twin", Twin())])


def test_a_hook_aerokit_does_not_define_is_refused():
    from aerokit import hookimpl

    class Typo:
        @hookimpl
        def aerokit_register_device(self, registry):  # missing "s"
            pass

    with pytest.raises(PluginError, match="does not define"):
        make_plugin_manager(extra=[("typo", Typo())], use_entry_points=False)


def test_a_failing_registration_is_isolated():
    from aerokit import hookimpl

    class Broken:
        @hookimpl
        def aerokit_register_tyres(self, registry):
            raise RuntimeError("boom")

    ps = make_plugin_manager(extra=[("broken", Broken())])
    assert any(f.name == "broken" and "boom" in f.error for f in ps.failures)
    assert "pacejka96" in ps.registry.names("tyre")


def test_a_hook_that_raises_registers_nothing_of_its_plugin():
    from aerokit import hookimpl
    from aerokit.plugins.pacejka96 import Pacejka96
    from aerokit.plugins.static_wing import StaticWing

    class Half:
        @hookimpl
        def aerokit_register_devices(self, registry):
            registry.add_device("half_wing", StaticWing)

        @hookimpl
        def aerokit_register_tyres(self, registry):
            registry.add_tyre("half_tyre", Pacejka96)
            raise RuntimeError("not ready")

    ps = make_plugin_manager(extra=[("half", Half())])
    (failure,) = [f for f in ps.failures if f.name == "half"]
    assert "aerokit_register_tyres failed: RuntimeError: not ready (at " in failure.error
    assert f"{__file__}:" in failure.error and "nothing the plugin registered is kept" in failure.error
    assert "Traceback" in failure.traceback and "not ready" in failure.traceback
    # neither the device of its first hook nor the tyre of the second; the plugin is not listed as loaded
    assert "half_wing" not in ps.registry.names("device") and "half_tyre" not in ps.registry.names("tyre")
    assert "half" not in [p.name for p in ps.plugins] and ps.manager.get_plugin("half") is None
    assert "static_wing" in ps.registry.names("device")  # the others load


def test_a_preferred_distribution_wins_a_component_name():
    from aerokit import hookimpl
    from aerokit.plugins.static_wing import StaticWing

    class TwinWing(StaticWing):
        pass

    class Twin:
        @hookimpl
        def aerokit_register_devices(self, registry):
            registry.add_device("static_wing", TwinWing)

    ps = make_plugin_manager(extra=[("twin", Twin())], prefer=["aerokit"])
    assert ps.registry.get("device", "static_wing") is StaticWing
    assert any(d.startswith("(in-process):twin's device 'static_wing'") and "chose aerokit's" in d
               for d in ps.disabled)
    ps = make_plugin_manager(extra=[("twin", Twin())], prefer=["(in-process)"])
    assert ps.registry.get("device", "static_wing") is TwinWing


def test_add_commands_reports_a_raising_or_replacing_plugin_and_keeps_the_others():
    import click

    from aerokit import hookimpl
    from aerokit.core.host.plugins import add_commands

    class Adds:
        @hookimpl
        def aerokit_add_commands(self, cli):
            cli.add_command(click.Command("hello"))

    class Raises:
        @hookimpl
        def aerokit_add_commands(self, cli):
            cli.add_command(click.Command("half"))
            raise RuntimeError("boom")

    class Replaces:
        @hookimpl
        def aerokit_add_commands(self, cli):
            cli.add_command(click.Command("run", help="not the real one"))

    group = click.Group(commands=[click.Command("run", help="the real one")])
    ps = make_plugin_manager(extra=[("adds", Adds()), ("raises", Raises()), ("replaces", Replaces())],
                             use_entry_points=False)
    failures = {f.name: f.error for f in add_commands(ps, group)}
    assert sorted(group.commands) == ["hello", "run"] and group.commands["run"].help == "the real one"
    line = Raises.aerokit_add_commands.__code__.co_firstlineno + 3  # the raise, with the file and line
    assert failures == {"raises": f"aerokit_add_commands failed: RuntimeError: boom (at {__file__}:{line}); its "
                                  "commands are not available",
                        "replaces": "aerokit_add_commands replaced the command run; a plugin may only add commands "
                                    "of new names; its commands are not available"}
