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
import math
import tomllib
from collections.abc import Mapping, Sequence
from pathlib import Path

import attrs

from ...config.document import set_key
from ...config.load import load_config
from ...config.tomlwrite import dumps
from ...contract.errors import ConfigError, OutputError
from ...results.atomic import ensure_folder, write_text
from ...results.sweep_index import one_line

SWEEP_KEYS = ("config", "configs", "tracks", "parameters", "output", "warm_start", "warm_mu_init")
WARM_MU_INIT = 1e-4  # barrier start of a warm-started point (docs/sweeps.md: measured against 1e-6 and 1e-5)
#: the most points a sweep solves without --max-points (docs/sweeps.md: a point is a solve of seconds
#: to minutes and leaves two files, and the index rewrites and the warm-start planning grow with the
#: square of the count: 10,000 points are days of solving and gigabytes of files; a larger count is
#: far more often a value list too long than a plan)
MAX_POINTS = 10_000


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
    #: values set in every base configuration before the point's own (``aerokit sweep --set``), and
    #: what messages about them name as their source
    overrides: tuple[tuple[str, object], ...] = ()
    overrides_origin: str = "override"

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
    text: str = attrs.field(default="", repr=False, eq=False)  # the content of ``toml``

    def row(self) -> dict:
        return {"point": self.id, "config": str(self.config), "track": self.track or "",
                **{k: v for k, v in self.values}}


def load_sweep(path: str | Path, *, output: str | Path | None = None, max_points: int = MAX_POINTS,
               overrides: Mapping | None = None, origin: str = "override") -> SweepSpec:
    """Read and check a sweep file; every problem names the file and the field. ``output``
    (relative to the current folder, as ``aerokit sweep -o``) replaces the file's ``output``.
    A sweep of more than ``max_points`` points (counted, not listed) is refused. ``overrides``:
    values set by key path in every base configuration (messages name them ``origin``)."""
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
    if not problems:
        problems += _size_problems(len(configs), len(tracks), [len(v) for _, v in items], max_points)
    if problems:
        raise SweepError([f"{src}: {p}" for p in problems], source=src)
    return SweepSpec(source=path.resolve(), configs=tuple(configs), tracks=tuple(tracks), parameters=tuple(items),
                     output=Path(output).resolve() if output is not None else (path.parent / out).resolve(),
                     warm_start=warm, warm_mu_init=float(mu), overrides=tuple((overrides or {}).items()),
                     overrides_origin=origin)


def count_points(spec: SweepSpec) -> int:
    """How many points ``spec`` has: configurations x tracks x the length of every value list."""
    return math.prod([len(spec.configs), max(len(spec.tracks), 1), *(len(v) for _, v in spec.parameters)])


def _size_problems(n_configs: int, n_tracks: int, lengths: Sequence[int], max_points: int) -> list[str]:
    factors = [n_configs, max(n_tracks, 1), *lengths]
    n = math.prod(factors)
    if n <= max_points:
        return []
    how = " x ".join(f"{f:,}" for f in factors)
    return [f"{n:,} points ({how}: configs x tracks x the values of each parameter) is more than the limit of "
            f"{max_points:,}; sweep fewer values, or pass --max-points {n} to solve them all"]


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


def expand(spec: SweepSpec, registry, *, write: bool = True) -> list[SweepPoint]:
    """Every point of the sweep (base configs checked first), each with its own configuration
    file written unless ``write`` is False (then :func:`write_points` writes them)."""
    bases = {c: load_config(c, registry) for c in spec.configs}  # ConfigError names the base file
    if spec.overrides:
        bases = {c: b.with_values(dict(spec.overrides), origin=spec.overrides_origin) for c, b in bases.items()}
    # values set in the bases are part of each point's identity (a rerun with others solves anew)
    set_in_base = [[[k, v] for k, v in spec.overrides]] if spec.overrides else []
    points_dir = spec.output / "points"
    tracks: Sequence[str | None] = spec.tracks or (None,)
    points = []
    for cpath, track in itertools.product(spec.configs, tracks):
        base = bases[cpath]
        group = hashlib.sha1(_canonical([str(cpath), track]).encode()).hexdigest()[:8]
        for combo in itertools.product(*[vals for _, vals in spec.parameters]):
            values = tuple(zip(spec.keys, combo))
            ident = "p" + hashlib.sha1(_canonical([str(cpath), track, [[k, v] for k, v in values], *set_in_base])
                                       .encode()).hexdigest()[:10]
            data = _point_data(spec, base, cpath, track, values)
            toml_path = points_dir / f"{ident}.toml"
            # comments of one line each: a name with a newline in it cannot add a line to the TOML
            head = [f"# point {ident} of the sweep {one_line(str(spec.source))}",
                    f"# base configuration: {one_line(str(cpath))}"]
            head += [f"# track: {one_line(track)}"] if track else []
            head += [f"# set in the base: {one_line(k)} = {_canonical(v)}" for k, v in spec.overrides]
            head += [f"# {k} = {_canonical(v)}" for k, v in values]
            points.append(SweepPoint(id=ident, config=cpath, track=track, values=values, toml=toml_path,
                                     result=points_dir / f"{ident}.h5", group=group,
                                     text="\n".join(head) + "\n\n" + dumps(data)))
    if write:
        write_points(spec, points)
    return points


def write_points(spec: SweepSpec, points: Sequence[SweepPoint]) -> None:
    """Write each point's configuration file into OUTPUT/points, a real folder of the output."""
    points_dir = spec.output / "points"
    if points_dir.is_symlink():
        raise OutputError(f"{points_dir} is a symbolic link; a sweep writes its points only into a folder of its "
                          f"output {spec.output}: remove the link")
    ensure_folder(points_dir)
    for p in points:
        write_text(p.toml, p.text, overwrite=True)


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
