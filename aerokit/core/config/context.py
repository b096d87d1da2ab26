"""A :class:`~aerokit.BuildContext` outside a run: the chassis and aero map of a car file, as a
run would hand them to its components (``aerokit.build_context``, and what ``aerokit.testing``
builds components with).

The study's car (Tables 1, 3-5) ships with the package, so this works after a plain install:
``aerokit/data/cars`` and ``aerokit/data/aero`` are the checkout's ``configs/cars`` and
``configs/aero``, packaged as data.
"""

from __future__ import annotations

from collections.abc import Mapping
from importlib.resources import files
from pathlib import Path
from typing import Any

from ..contract.aero import PolynomialAeroMap
from ..contract.errors import ConfigError
from ..contract.interfaces import BuildContext
from .document import Document, _merge
from .structure import load_component_config
from .vehicle import VehicleConfig

#: the car of the study, as shipped: the DrivAer hp-F of Tables 1, 3 and 5 with the Table 4 aero map
STUDY_CAR = "drivaer-hpf"
_CAR_FILE = object()  # aero_map default: the map the car file names


def car_file(name: str = STUDY_CAR) -> Path:
    """The path of a car shipped with aerokit (``aerokit/data/cars/NAME.toml``)."""
    path = Path(str(files("aerokit") / "data" / "cars" / f"{name}.toml"))
    if not path.is_file():
        shipped = sorted(p.stem for p in path.parent.glob("*.toml")) if path.parent.is_dir() else []
        raise ConfigError(f"no car {name!r} ships with aerokit; shipped: {', '.join(shipped) or '(none)'}")
    return path


def build_context(car: str | Path | None = None, *, vehicle: Mapping[str, Any] | None = None,
                  aero_map: Any = _CAR_FILE, base_dir: str | Path | None = None) -> BuildContext:
    """The BuildContext a run of ``car`` gives its components.

    :param car: a car or run configuration file (its ``extends`` are followed); default: the
        study's car, shipped with aerokit. Only its ``[vehicle]`` table and ``[aero] map`` are read.
    :param vehicle: keys of ``[vehicle]`` to change, validated like the file's (a nested table
        such as ``steering`` merges key by key), e.g. ``{"h_rw": 1.1}``.
    :param aero_map: a map file, a :class:`~aerokit.PolynomialAeroMap`, or None for none;
        default: the one the car file names.
    :param base_dir: the folder a component's relative paths are read from (a run's is its
        configuration's folder); default: the car file's folder.
    :raises ConfigError: a car file or a vehicle key that is not valid, naming the file and key.
    """
    path = Path(car) if car is not None else car_file()
    data = Document.read(path).data
    table = data.get("vehicle")
    if not isinstance(table, Mapping):
        raise ConfigError(f"{path}: vehicle: missing; a car file has a [vehicle] table", source=str(path))
    table = _merge(dict(table), dict(vehicle or {}), None, "")
    chassis = load_component_config(VehicleConfig, table, path="vehicle", source=str(path))
    if aero_map is _CAR_FILE:
        named = data.get("aero", {}).get("map") if isinstance(data.get("aero"), Mapping) else None
        amap = PolynomialAeroMap.load(named) if isinstance(named, str) else None
    elif aero_map is None or isinstance(aero_map, PolynomialAeroMap):
        amap = aero_map
    else:
        amap = PolynomialAeroMap.load(aero_map)
    return BuildContext(vehicle=chassis, aero_map=amap,
                        base_dir=Path(base_dir) if base_dir is not None else path.resolve().parent)
