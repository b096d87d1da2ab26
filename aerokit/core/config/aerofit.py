"""Fitting Eq. (25) polynomials to tabulated CFD samples (what Section 4.3 / Figure 7 did).

Samples are a CSV file with a header: ``angle`` (deg) and one column per force component
(``CL_front``, ``CL_rear``, ``CL_left``, ``CL_right``, ``CD``, ``CS_front``, ``CS_rear``; any
subset), each the coefficient increment at that angle relative to zero actuation. Each
component is fitted by least squares with P(1..N) and no constant term, as Eq. (25) has none.
"""

from __future__ import annotations

import csv
from pathlib import Path

import attrs
import numpy as np

from ..contract.aero import COMPONENTS
from ..contract.errors import ConfigError
from .tomlwrite import dumps


@attrs.frozen(kw_only=True)
class ComponentFit:
    component: str
    coefficients: tuple[float, ...]
    rms: float
    max_abs: float
    r2: float


MAX_ANGLE_DEG = 180.0  # |angle| of a sample
MAX_COEFFICIENT = 100.0  # |coefficient| of a sample: aero coefficients are of order 1


def read_samples(path: Path) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{path}: cannot read the samples file: {exc}") from None
    rows = list(csv.reader([ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]))
    if not rows:
        raise ConfigError(f"{path}: no data")
    header = [h.strip() for h in rows[0]]
    if not header or header[0] != "angle":
        raise ConfigError(f"{path}: the first column must be 'angle' (deg); got {header[:1]}")
    unknown = [h for h in header[1:] if h not in COMPONENTS]
    if unknown:
        raise ConfigError(f"{path}: unknown columns {unknown}; allowed: {', '.join(COMPONENTS)}")
    data = []
    for i, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise ConfigError(f"{path}: row {i} has {len(row)} values, the header has {len(header)}")
        try:
            data.append([float(x) for x in row])
        except ValueError:
            raise ConfigError(f"{path}: row {i}: not a number in {row}") from None
    arr = np.array(data)
    if arr.shape[0] < 2:
        raise ConfigError(f"{path}: need at least two samples")
    if not np.all(np.isfinite(arr)):
        raise ConfigError(f"{path}: NaN or infinite values")
    for j, (name, limit, unit, what) in enumerate([("angle", MAX_ANGLE_DEG, " deg", "a wing angle")]
                                                   + [(h, MAX_COEFFICIENT, "", "an aero coefficient") for h in header[1:]]):
        far = np.flatnonzero(np.abs(arr[:, j]) > limit)
        if far.size:
            raise ConfigError(f"{path}: row {far[0] + 2}, column {name}: {arr[far[0], j]:g}{unit} is not {what} "
                              f"(at most {limit:g}{unit} either way)")
    return arr[:, 0], {h: arr[:, j + 1] for j, h in enumerate(header[1:])}


def fit(angle: np.ndarray, values: dict[str, np.ndarray], order: int) -> list[ComponentFit]:
    if not 1 <= order <= 9:
        raise ConfigError(f"--order must be between 1 and 9 (got {order})")
    if angle.size < order:
        raise ConfigError(f"{angle.size} samples cannot determine {order} coefficients; lower --order")
    V = np.column_stack([angle ** (i + 1) for i in range(order)])  # no constant term (Eq. 25)
    out = []
    for comp, y in values.items():
        coef, *_ = np.linalg.lstsq(V, y, rcond=None)
        res = y - V @ coef
        ss = float(np.sum((y - y.mean()) ** 2))
        out.append(ComponentFit(component=comp, coefficients=tuple(float(c) for c in coef),
                                rms=float(np.sqrt(np.mean(res ** 2))), max_abs=float(np.max(np.abs(res))),
                                r2=1.0 - float(np.sum(res ** 2)) / ss if ss > 0 else 1.0))
    return out


def element_toml(name: str, angle: np.ndarray, fits: list[ComponentFit]) -> str:
    table = {"elements": {name: {"range": [float(angle.min()), float(angle.max())],
                                 **{f.component: list(f.coefficients) for f in fits}}}}
    return dumps(table)
