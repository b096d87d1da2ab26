"""A device's ``law`` table: which family commands which of its controls, with which weights.

    [[devices]]
    name = "rear_wing"
    plugin = "tilt_rear_wing"
    aoa = "active"
    law = { form = "table", inputs = ["vx", "ay"], knots = [5, 4] }

``form`` names a registered law family (``aerokit plugins``; ``"schedule"``: no law, the control
a free function of the distance, as without the table). ``controls`` lists the device's controls
it commands (default: all of them), ``coefficients`` gives weights per control (the initial
guess, or the law itself with ``fixed = true``: a law tuned elsewhere, e.g. by ``aerokit law
fit``). Every other key is the family's own (its ``Config``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import attrs

from ..contract.errors import PluginError
from .structure import shown, structure

GENERIC = ("form", "controls", "coefficients", "fixed")
SCHEDULE = "schedule"


@attrs.frozen(kw_only=True)
class LawConfig:
    """A validated ``law`` table."""

    form: str
    cls: type
    config: Any
    controls: tuple[str, ...] = ()  # empty: every control of the device
    coefficients: Mapping[str, tuple[float, ...]] = attrs.field(factory=dict)
    fixed: bool = False


def law_config(tbl: Any, where: str, registry, problems: list[str]) -> LawConfig | None:
    """The ``law`` table at ``where`` validated (None for ``form = "schedule"`` or a problem,
    which is appended to ``problems`` naming the key and what is allowed)."""
    if not isinstance(tbl, Mapping):
        problems.append(f"{where}: must be a table, e.g. law = {{ form = \"linear\", inputs = [\"vx^2\", \"ay\"] }} "
                        f"(got {shown(tbl)})")
        return None
    families = registry.names("law")
    form = tbl.get("form")
    if form == SCHEDULE:
        extra = [k for k in tbl if k != "form"]
        if extra:
            problems.append(f"{where}: form = \"schedule\" (a free function of the distance) takes no other keys "
                            f"(got {', '.join(extra)})")
        return None
    if not isinstance(form, str):
        problems.append(f"{where}.form: missing or not a name; one of: {', '.join([SCHEDULE, *families])}")
        return None
    try:
        cls = registry.get("law", form)
    except PluginError as exc:
        problems.append(f"{where}.form: {exc} (or \"{SCHEDULE}\": no law)")
        return None
    start = len(problems)
    controls = tbl.get("controls", ())
    if not isinstance(controls, (list, tuple)) or not all(isinstance(c, str) for c in controls):
        problems.append(f"{where}.controls: must be a list of the device's control names (got {shown(controls)})")
    coefficients = tbl.get("coefficients", {})
    if not isinstance(coefficients, Mapping) or not all(
            isinstance(v, (list, tuple)) and all(isinstance(x, (int, float)) and not isinstance(x, bool)
                                                  and math.isfinite(x) for x in v) for v in coefficients.values()):
        problems.append(f"{where}.coefficients: must be a table of finite numbers per control, e.g. "
                        f"coefficients = {{ aoa = [8.0, -1.5] }} (got {shown(coefficients)})")
    fixed = tbl.get("fixed", False)
    if not isinstance(fixed, bool):
        problems.append(f"{where}.fixed: must be true or false (got {shown(fixed)})")
    own = {k: v for k, v in tbl.items() if k not in GENERIC}
    cfg = structure(cls.Config, own, path=where, problems=problems)
    if len(problems) > start or cfg is attrs.NOTHING:
        return None
    return LawConfig(form=form, cls=cls, config=cfg, controls=tuple(controls),
                     coefficients={k: tuple(float(x) for x in v) for k, v in coefficients.items()}, fixed=fixed)
