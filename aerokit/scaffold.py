"""``aerokit plugins new KIND NAME``: write the skeleton of a plugin package that installs and passes
its own tests before the author changes a line.

The skeleton uses only aerokit's public API (``aerokit``, ``aerokit.config``, ``aerokit.testing``),
registers through an ``aerokit`` entry point exactly as the built-ins do, and carries a README, a
test file and a pyproject. Each kind shows what its interface allows: the device a control or,
in its static mode, a design parameter, and an output; the powertrain a design parameter that can
also be made a control, a limit and an output; the tyre and the track source the methods aerokit
calls. Files are written into a new folder; an existing folder is refused.

The files are templates shipped as package data in ``aerokit/data/scaffold``: the pyproject,
README and ``__init__.py`` every kind shares, and for each kind its component module, its test
file and the run-configuration snippet of its README. ``string.Template`` fills in the names
(``${cls}``, ``${module}``, ...); a template that names a key not given raises KeyError.
"""

from __future__ import annotations

import keyword
import re
from importlib.resources import files
from pathlib import Path
from string import Template

from aerokit.core.contract.errors import AerokitError
from aerokit.core.results.atomic import write_text

KINDS = ("device", "tyre", "powertrain", "track")

_SUMMARY = {"device": "a deployable aero device, active or static",
            "tyre": "a linear-saturating tyre model",
            "powertrain": "a rear-drive motor with brakes split by a brake balance",
            "track": "a generated stadium track"}
_HOOK = {"device": "devices", "tyre": "tyres", "powertrain": "powertrains", "track": "tracks"}


def _filled(template: str, fill: dict[str, str]) -> str:
    """The template ``aerokit/data/scaffold/TEMPLATE.tmpl`` with its ``${key}`` names filled in."""
    text = files("aerokit").joinpath("data", "scaffold", f"{template}.tmpl").read_text(encoding="utf-8")
    return Template(text).substitute(fill)


MAX_NAME = 40  # characters of a plugin's name: its folder aerokit-NAME and module stay short file names


def new_plugin(kind: str, name: str, directory: Path, *, summary: str | None = None, state: bool = False) -> list[Path]:
    """Write a plugin package skeleton for ``kind`` named ``name`` into ``directory``/aerokit-NAME.

    ``summary``: the one-line description (the component's ``summary``, the package's description,
    the README), else a placeholder to edit; ``state``: a device with a state of its own (an
    actuator temperature, its rate and a lap summary)."""
    if kind not in KINDS:
        raise AerokitError(f"plugin kind {kind!r} has no template; choose one of: {', '.join(KINDS)}")
    if not re.fullmatch(r"[a-z][a-z0-9_]*", name) or keyword.iskeyword(name):
        raise AerokitError(f"plugin name {name[:60]!r}: use lower-case letters, digits and underscores, "
                           "starting with a letter (it becomes the TOML plugin name and a Python identifier)")
    if len(name) > MAX_NAME:
        raise AerokitError(f"plugin name {name[:20]!r}... is {len(name)} characters long; at most {MAX_NAME} (it "
                           "names the package folder, its module and its classes)")
    dist = "aerokit-" + name.replace("_", "-")
    module = "aerokit_" + name
    cls = "".join(part.capitalize() for part in name.split("_"))
    root = Path(directory) / dist
    if root.exists():
        raise AerokitError(f"{root} already exists; choose another name or folder (nothing was written)")
    if state and kind != "device":
        raise AerokitError(f"--state: only the device skeleton has a state option (not the {kind})")
    summary = " ".join((summary or _SUMMARY[kind]).split()).rstrip(".")
    if not summary or any(ch in summary for ch in '"\\$`'):
        raise AerokitError("--summary: one line of text without quotes, backslashes, $ or backticks")
    fill = {"dist": dist, "module": module, "cls": cls, "name": name, "kind": kind, "hook": _HOOK[kind],
            "summary": summary, "pad": " " * max(0, 12 - len(name))}
    if kind == "device":
        names = ["AeroCoefficients", "Device", "Output", "ParamSpec", "PointState", "VarSpec"]
        fill.update(imports=", ".join(sorted(names + (["StateSpec", "Summary"] if state else []))),
                    state_config=_filled("device/state/config", fill) if state else "",
                    state_methods=_filled("device/state/methods", fill) if state else "",
                    state_tests=_filled("device/state/test", fill) if state else "")
    if kind == "track":
        fill.update(exports=cls, all=f'"{cls}"', register=f'registry.add_track_source("{name}", {cls}())')
    else:
        fill.update(exports=f"{cls}, {cls}Config", all=f'"{cls}", "{cls}Config"',
                    register=f'registry.add_{kind}("{name}", {cls})')
    fill["usage"] = _filled(f"{kind}/usage.toml", fill).removesuffix("\n")
    written = {
        root / "pyproject.toml": _filled("pyproject.toml", fill),
        root / "README.md": _filled("README.md", fill),
        root / "src" / module / "__init__.py": _filled("__init__.py", fill),
        root / "src" / module / f"{kind}.py": _filled(f"{kind}/{kind}.py", fill),
        root / "tests" / f"test_{name}.py": _filled(f"{kind}/test.py", fill),
    }
    try:
        root.mkdir(parents=True)  # new, so nothing in it can be someone else's
    except FileExistsError:
        raise AerokitError(f"{root} already exists; choose another name or folder (nothing was written)") from None
    except OSError as exc:
        raise AerokitError(f"cannot create {root}: {exc.strerror}") from None
    for path, text in written.items():
        write_text(path, text)
    return list(written)
