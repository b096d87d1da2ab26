"""A sweep file and its points: base configurations x tracks x values of config key paths.

A sweep file names base configurations, optional tracks, and values for any config key path
(``vehicle.mass``, ``powertrain.brake_balance``, ``devices.rear_wing.angle``, a device bound
such as ``devices.rear_wing.angle.max``). Every point becomes a self-contained TOML file: the
resolved base configuration with the point's values, which the point is solved from and which
stays beside its result.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import tomllib
from collections.abc import Mapping, Sequence
from pathlib import Path

import attrs

from ...config.document import set_key
from ...config.load import load_config
from ...config.tomlwrite import dumps
from ...contract.errors import ConfigError
from ...results.atomic import ensure_folder, write_text

SWEEP_KEYS = ("config", "configs", "tracks", "parameters", "output", "warm_start", "warm_mu_init")
WARM_MU_INIT = 1e-4  # barrier start of a warm-started point (docs/sweeps.md: measured against 1e-6 and 1e-5)


class SweepError(ConfigError):
    """The sweep file is invalid (exit code 2)."""

    def __init__(self, problems, source=None):
        super().__init__(problems, source)
        n = len(self.problems)
        lines = "\n".join(f"  - {p}" for p in self.problems)
        self.args = (f"invalid sweep file {source or ''} ({n} problem{'s' if n != 1 else ''}):\n{lines}",)


@attrs.frozen(kw_only=True)
class SweepSpec:
    source: Path
    configs: tuple[Path, ...]
    tracks: tuple[str, ...]  # empty: each configuration's own track
    parameters: tuple[tuple[str, tuple], ...]  # (key path, values), in file order
    output: Path
    warm_start: bool = True
    warm_mu_init: float = WARM_MU_INIT

    @property
    def keys(self) -> tuple[str, ...]:
        return tuple(k for k, _ in self.parameters)


@attrs.frozen(kw_only=True)
class SweepPoint:
    id: str
    config: Path  # base configuration
    track: str | None
    values: tuple[tuple[str, object], ...]
    toml: Path  # the point's own resolved configuration
    result: Path
    group: str  # points of one group share a warm start

    def row(self) -> dict:
        return {"point": self.id, "config": str(self.config), "track": self.track or "",
                **{k: v for k, v in self.values}}


def load_sweep(path: str | Path, *, output: str | Path | None = None) -> SweepSpec:
    """Read and check a sweep file; every problem names the file and the field. ``output``
    (relative to the current folder, as ``aerokit sweep -o``) replaces the file's ``output``."""
    path = Path(path)
    src = str(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise SweepError(f"{src}: file not found", source=src) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SweepError(f"{src}: cannot read: {exc}", source=src) from None
    except tomllib.TOMLDecodeError as exc:
        raise SweepError(f"{src}: not valid TOML: {exc}", source=src) from None
    problems = []
    for key in data:
        if key not in SWEEP_KEYS:
            problems.append(f"{key}: unknown key; allowed: {', '.join(SWEEP_KEYS)}")
    raw = data.get("configs", data.get("config"))
    if "config" in data and "configs" in data:
        problems.append("config, configs: give one of them")
    if isinstance(raw, str):
        raw = [raw]
    configs: list[Path] = []
    if not isinstance(raw, list) or not raw or not all(isinstance(c, str) for c in raw):
        problems.append("configs: the base configuration file(s), e.g. config = \"configs/quickstart.toml\" "
                        "or configs = [\"c1.toml\", \"c4.toml\"] (paths relative to this file)")
    else:
        for c in raw:
            p = (path.parent / c).resolve()
            if not p.is_file():
                problems.append(f"configs: {c}: file not found (looked at {p})")
            configs.append(p)
    tracks = data.get("tracks", [])
    if not isinstance(tracks, list) or not all(isinstance(t, str) and t for t in tracks):
        problems.append("tracks: a list of track names or CSV paths, e.g. tracks = [\"quickstart\", \"Monza\"]")
        tracks = []
    tracks = [str((path.parent / t).resolve()) if t.lower().endswith(".csv") else t for t in tracks]
    params = data.get("parameters", {})
    items: list[tuple[str, tuple]] = []
    if not isinstance(params, Mapping):
        problems.append("parameters: a table of key path = [values], e.g. \"vehicle.mass\" = [1500.0, 1600.0]")
        params = {}
    for key, vals in params.items():
        where = f"parameters.\"{key}\""
        parts = key.split("+")
        bad = _key_problem(parts)
        if bad:
            problems.append(f"{where}: {bad}")
            continue
        if not isinstance(vals, list) or not vals:
            problems.append(f"{where}: a non-empty list of values")
            continue
        if len(parts) > 1 and not all(isinstance(v, list) and len(v) == len(parts) for v in vals):
            problems.append(f"{where}: keys joined by '+' move together: each value is a list of {len(parts)} "
                            f"(one per key), e.g. [[1565.0, 1375.0], [1665.0, 1475.0]] for "
                            "vehicle.mass+vehicle.sprung_mass")
            continue
        if len(set(map(_canonical, vals))) != len(vals):
            problems.append(f"{where}: values repeat")
            continue
        items.append((key, tuple(vals)))
    if not items and not tracks and len(configs) < 2:
        problems.append("parameters: nothing to sweep; give parameter values, tracks, or several configs")
    out = data.get("output", f"results/sweep-{path.stem}")
    if not isinstance(out, str) or not out:
        problems.append("output: the folder for the point results and the index (relative to this file)")
        out = f"results/sweep-{path.stem}"
    warm = data.get("warm_start", True)
    if not isinstance(warm, bool):
        problems.append("warm_start: true or false")
        warm = True
    mu = data.get("warm_mu_init", WARM_MU_INIT)
    if isinstance(mu, bool) or not isinstance(mu, (int, float)) or not 0 < mu < 1:
        problems.append(f"warm_mu_init: a barrier parameter between 0 and 1, e.g. 1e-4 (got {mu!r})")
        mu = WARM_MU_INIT
    if problems:
        raise SweepError([f"{src}: {p}" for p in problems], source=src)
    return SweepSpec(source=path.resolve(), configs=tuple(configs), tracks=tuple(tracks), parameters=tuple(items),
                     output=Path(output).resolve() if output is not None else (path.parent / out).resolve(),
                     warm_start=warm, warm_mu_init=float(mu))


def _key_problem(parts: Sequence[str]) -> str | None:
    """What is wrong with the key paths of one sweep axis (several when joined by '+'), or None."""
    for key in parts:
        if not key or not all(part.isidentifier() for part in key.split(".")):
            return "a key path of identifiers separated by dots, e.g. vehicle.mass (or several joined by '+')"
        if key.split(".")[0] not in ("vehicle", "tyre", "powertrain", "devices", "grid", "solver", "track", "aero"):
            return ("the first part must be a config section: vehicle, tyre, powertrain, devices, grid, solver, "
                    "track or aero")
        if key.startswith("devices.") and len(key.split(".")) < 3:
            return "name the device and its key, e.g. devices.rear_wing.angle"
    if len(set(parts)) != len(parts):
        return "a key appears twice"
    return None


def _canonical(v) -> str:
    return json.dumps(v, sort_keys=True)


def expand(spec: SweepSpec, registry) -> list[SweepPoint]:
    """Every point of the sweep with its own configuration file written (base configs checked first)."""
    bases = {c: load_config(c, registry) for c in spec.configs}  # ConfigError names the base file
    points_dir = spec.output / "points"
    ensure_folder(points_dir)
    tracks: Sequence[str | None] = spec.tracks or (None,)
    combos = list(itertools.product(*[vals for _, vals in spec.parameters])) or [()]
    points = []
    for cpath, track in itertools.product(spec.configs, tracks):
        base = bases[cpath]
        group = hashlib.sha1(_canonical([str(cpath), track]).encode()).hexdigest()[:8]
        for combo in combos:
            values = tuple(zip(spec.keys, combo))
            ident = "p" + hashlib.sha1(_canonical([str(cpath), track, [[k, v] for k, v in values]]).encode()).hexdigest()[:10]
            data = _point_data(spec, base, cpath, track, values)
            toml_path = points_dir / f"{ident}.toml"
            head = [f"# point {ident} of the sweep {spec.source}", f"# base configuration: {cpath}"]
            head += [f"# track: {track}"] if track else []
            head += [f"# {k} = {_canonical(v)}" for k, v in values]
            write_text(toml_path, "\n".join(head) + "\n\n" + dumps(data), overwrite=True)
            points.append(SweepPoint(id=ident, config=cpath, track=track, values=values, toml=toml_path,
                                     result=points_dir / f"{ident}.h5", group=group))
    return points


def _point_data(spec: SweepSpec, base, cpath: Path, track: str | None, values) -> dict:
    """The configuration data of one point: the base's, with the point's track and values (not
    validated here: an invalid point is recorded with its error when it is solved)."""
    data = copy.deepcopy(base.data)
    solver = data.setdefault("solver", {})
    if spec.warm_start and isinstance(solver, dict):
        solver.setdefault("warm_mu_init", spec.warm_mu_init)  # a value the configuration sets wins
    if track is not None:
        data["track"] = {"path": track} if track.lower().endswith(".csv") else {"name": track}
    for k, v in values:
        try:
            for sub, sv in zip(k.split("+"), v) if "+" in k else [(k, v)]:
                set_key(data, sub, sv)
        except KeyError as exc:
            raise SweepError(f"{spec.source}: parameters.\"{k}\": {exc.args[0]} (base {cpath})",
                             source=str(spec.source)) from None
    return data
