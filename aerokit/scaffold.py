"""``aerokit plugins new KIND NAME``: write the skeleton of a plugin package that installs and passes
its own contract tests before the author changes a line.

The skeleton uses only aerokit's public API (``aerokit``, ``aerokit.config``, ``aerokit.testing``),
registers through an ``aerokit`` entry point exactly as the built-ins do, and carries a README, a
test file and a pyproject. Files are written into a new folder; an existing folder is refused.
"""

from __future__ import annotations

import keyword
import re
from pathlib import Path

from aerokit.core.results.atomic import write_text
from aerokit.core.contract.errors import AerokitError

KINDS = ("device", "tyre")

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

from .{kind} import {cls}, {cls}Config

__all__ = ["{cls}", "{cls}Config"]
__version__ = "0.1.0"
AEROKIT_PLUGIN_API = 1  # the aerokit plugin interface this package was written for


@hookimpl
def aerokit_register_{hook}(registry):
    """Register the ``{name}`` {kind}."""
    registry.add_{kind}("{name}", {cls})
'''

_DEVICE = '''"""The ``{name}`` device: one control, ``deploy`` (0 stowed, 1 deployed), and its aero effect.

Replace the coefficients below by your CFD's. Units and signs: docs/plugins.md of aerokit
(lift coefficients negative for downforce, side force positive to the left).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import attrs

from aerokit import AeroCoefficients, Device, VarSpec
from aerokit.config import field, gt, weights3


@attrs.frozen(kw_only=True)
class {cls}Config:
    drag_delta: float = field(unit="-", default=0.010, doc="change of C_D when fully deployed")
    rear_lift_delta: float = field(unit="-", default=-0.050,
                                   doc="change of C_L,rear when fully deployed (< 0: more downforce)")
    rate_limit: float = field(unit="1/s", default=2.0, validator=gt(0.0), doc="deployment rate")
    regularisation: tuple[float, ...] = field(default=(0.0, 0.0, 0.1), validator=weights3,
                                              doc="r0, r1, r2 of Eq. (43) on the deployment")


class {cls}(Device):
    """{summary}."""

    Config = {cls}Config
    summary = "{summary}"

    def controls(self) -> Sequence[VarSpec]:
        c = self.config
        return (VarSpec(name="deploy", unit="-", lower=0.0, upper=1.0, scale=1.0, initial=0.0,
                        rate_limit=c.rate_limit, regularisation=c.regularisation,
                        description="deployment (0 stowed, 1 deployed)"),)

    def aero(self, values: Mapping[str, Any]) -> AeroCoefficients:
        d = values["deploy"]
        c = self.config
        # symmetric device: its lift change is shared equally by the left and right sides
        return AeroCoefficients(CD=c.drag_delta * d, CL_rear=c.rear_lift_delta * d,
                                CL_left=0.5 * c.rear_lift_delta * d, CL_right=0.5 * c.rear_lift_delta * d)
'''

_TYRE = '''"""The ``{name}`` tyre: a linear-saturating tyre, F = D tanh(C s / D) with D = mu(Fz) Fz.

Replace the model by yours; keep forces smooth (IPOPT needs exact second derivatives).
Units and signs: docs/plugins.md of aerokit.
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
    longitudinal_stiffness: float = field(unit="1", default=20.0, validator=gt(0.0),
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

    def peak_slip(self) -> tuple[float, float]:
        # tanh saturates: 2 / stiffness is where it reaches 96 % of its limit
        c = self.config
        return 2.0 * c.mu0 / c.longitudinal_stiffness, 2.0 * c.mu0 / c.cornering_stiffness
'''

_TEST = '''"""The ``{name}`` {kind} keeps aerokit's plugin contract (run: pytest)."""

from importlib.metadata import entry_points

from aerokit.testing import check_{kind}

from {module} import {cls}


def test_contract():
    check_{kind}({cls}{symmetric})


def test_registered_through_its_entry_point():
    names = [ep.name for ep in entry_points(group="aerokit")]
    assert "{name}" in names
'''

_README = '''# {dist}

{summary}: an [aerokit](https://pypi.org/project/aerokit/) {kind} plugin, generated by
`aerokit plugins new {kind} {name}`.

```bash
pip install -e ".[test]"     # from this folder
aerokit plugins              # lists {name} from distribution {dist}
pytest                       # aerokit's contract checks on your {kind}
```

Use it in a run config:

```toml
{usage}
```

The interfaces, units and sign conventions are in aerokit's docs/plugins.md.
'''

_USAGE = {
    "device": '[[devices]]\nname = "my_{name}"\nplugin = "{name}"\nrate_limit = 2.0',
    "tyre": '[tyre]\nplugin = "{name}"\nmu0 = 1.4',
}
_SUMMARY = {"device": "an aerodynamic device with one deployable control",
            "tyre": "a linear-saturating tyre model"}
_BODY = {"device": _DEVICE, "tyre": _TYRE}
_HOOK = {"device": "devices", "tyre": "tyres"}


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
            "summary": _SUMMARY[kind], "symmetric": ", symmetric=True" if kind == "device" else ""}
    fill["usage"] = _USAGE[kind].format(**fill)
    files = {
        root / "pyproject.toml": _PYPROJECT.format(**fill),
        root / "README.md": _README.format(**fill),
        root / "src" / module / "__init__.py": _INIT.format(**fill),
        root / "src" / module / f"{kind}.py": _BODY[kind].format(**fill),
        root / "tests" / f"test_{name}.py": _TEST.format(**fill),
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
