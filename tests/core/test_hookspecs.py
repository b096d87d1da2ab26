"""Every hook is documented with its parameters (datasette's rule) and prefixed ``aerokit_``."""

import inspect

from aerokit.core.host import hookspecs


def _specs():
    return [f for n, f in inspect.getmembers(hookspecs, inspect.isfunction) if hasattr(f, "aerokit_spec")]


def test_hooks_are_prefixed_and_documented():
    specs = _specs()
    assert {f.__name__ for f in specs} >= {"aerokit_register_devices", "aerokit_register_tyres",
                                           "aerokit_register_powertrains", "aerokit_register_tracks",
                                           "aerokit_add_commands"}
    for f in specs:
        assert f.__name__.startswith("aerokit_")
        doc = inspect.getdoc(f) or ""
        for param in inspect.signature(f).parameters:
            assert f":param {param}:" in doc, f"{f.__name__} does not document {param}"
        assert "versionadded" in doc
