"""The result of a run: numpy arrays and plain values only (no CasADi), ready for HDF5 and reports."""

from __future__ import annotations

import math
from typing import Any

import attrs
import numpy as np

from ..contract.errors import import_optional
from ..contract.variables import ParamSpec


@attrs.frozen(kw_only=True, eq=False)
class Series:
    """A quantity over distance: values, unit and a one-line description."""

    values: np.ndarray
    unit: str
    description: str = ""

    def __repr__(self) -> str:
        v = np.asarray(self.values)
        span = f", {np.nanmin(v):.4g} to {np.nanmax(v):.4g}" if v.size and v.dtype.kind in "fiu" else ""
        return f"Series({v.size} values in {self.unit}{span}" + (f": {self.description}" if self.description else "") + ")"


@attrs.frozen(kw_only=True)
class Parameter(ParamSpec):
    """A design parameter in a result: the model's record (:class:`~aerokit.ParamSpec`: fixed, or
    optimised in [lower, upper]) with ``value`` the value at the optimum."""

    #: d(objective)/d(value) at the optimum (s per unit; objective = lap time + regularisation), from
    #: the bound multiplier: for a fixed parameter, the effect of changing it; for an optimised one at
    #: a bound, the effect of moving that bound; ~0 for an optimised one inside its bounds
    sensitivity: float = float("nan")

    @classmethod
    def at_optimum(cls, spec: ParamSpec, value: float, sensitivity: float) -> "Parameter":
        return cls(**{**attrs.asdict(spec, recurse=False), "value": value, "sensitivity": sensitivity})

    @property
    def optimised(self) -> bool:
        """``optimise``, under the name of the result file's attribute (docs/results-format.md)."""
        return self.optimise


@attrs.frozen(kw_only=True)
class ValueSensitivity:
    """d(objective)/d(value) at the optimum, in s per unit of the value (objective = lap time + regularisation)."""

    key: str  # config key path ("a+b": both changed by the same amount)
    value: float  # the (first) value at the optimum
    sensitivity: float  # s per unit
    step: float  # the absolute step of the central difference
    error: str = ""  # why it could not be computed (sensitivity is then nan)
    unit: str = ""  # the value's unit as its field declares it ("-": dimensionless; "": not known)


@attrs.frozen(kw_only=True)
class SolveStage:
    """One IPOPT solve of a run (e.g. the relaxed-steering-rate stage, then the final one)."""

    name: str
    return_status: str
    success: bool
    iterations: int
    wall_time: float
    objective: float
    function_time: float = 0.0  # of wall_time: evaluating the NLP functions and derivatives
    options: dict = attrs.field(factory=dict)


@attrs.frozen(kw_only=True)
class SolverStats:
    return_status: str
    success: bool
    iterations: int
    wall_time: float  # whole run (build + solve)
    build_time: float
    solve_time: float
    objective: float
    regularisation: float
    n_variables: int
    n_constraints: int
    stages: tuple[SolveStage, ...]
    primal_infeasibility: float
    linear_solver: str = "mumps"
    history: dict = attrs.field(factory=dict)  # iteration, objective, inf_pr, inf_du, time arrays


@attrs.frozen(kw_only=True, eq=False)
class TrackData:
    name: str
    origin: str
    length: float
    s: np.ndarray
    x: np.ndarray
    y: np.ndarray
    heading: np.ndarray
    kappa: np.ndarray
    width_left: np.ndarray
    width_right: np.ndarray
    sectors: tuple[float, ...]
    #: the road in 3-D at ``s`` (None on a flat track): elevation (m, up +), slope (rad, uphill +),
    #: banking (rad, right edge lower +)
    elevation: np.ndarray | None = None
    slope: np.ndarray | None = None
    banking: np.ndarray | None = None

    @property
    def three_dimensional(self) -> bool:
        return self.slope is not None

    def __repr__(self) -> str:
        return (f"TrackData({self.name!r}, {self.length:.0f} m, {len(self.s)} centre-line points, "
                f"{len(self.sectors)} sector boundaries)")


@attrs.frozen(kw_only=True)
class LapSummary:
    """A figure of the lap a component declared (aerokit.Summary), evaluated: ``value`` in ``unit``."""

    component: str  # the name of the component that declared it (a device's, the powertrain's)
    name: str
    label: str
    value: float
    unit: str
    channel: str  # the trajectory's channel it summarises
    take: str  # what of it (aerokit.core.contract.variables.SUMMARY_TAKES)
    description: str = ""
    scale: float = 1.0  # value = (the channel's figure in its own unit) * scale


@attrs.frozen(kw_only=True)
class Provenance:
    """Where a result came from: the configuration, when, which aerokit and plugins, which command."""

    config_text: str
    config_source: str
    created_utc: str
    aerokit_version: str
    command: str
    plugins: tuple[dict, ...]  # name, distribution, version
    components: tuple[dict, ...]  # kind, instance name, plugin name


@attrs.frozen(kw_only=True, eq=False)
class Solution:
    """A solved lap as the transcription hands it over (aerokit.core.ocp.sample.sample_solution):
    the trajectory at the collocation points, the mesh states, the design parameters, what the
    components declared for the user, and the guard-rail checks."""

    s: np.ndarray
    t: np.ndarray
    laptime: float
    sector_times: tuple[float, ...]
    trajectory: dict[str, Series]
    groups: dict[str, tuple[str, ...]]
    mesh: dict[str, np.ndarray]
    parameters: tuple[Parameter, ...]
    integrals: dict
    summaries: tuple[LapSummary, ...]
    component_states: tuple[dict, ...]
    warm_start: dict[str, np.ndarray]
    laws: tuple[dict, ...] = ()
    checks: dict = attrs.field(factory=dict)
    valid: bool = True
    invalid_reason: str = ""
    interval_error: np.ndarray | None = None


@attrs.frozen(kw_only=True, eq=False)
class Result:
    """Everything a run produced. ``trajectory`` is sampled at the collocation points (``s``)."""

    config_text: str
    config_source: str
    created_utc: str
    aerokit_version: str
    command: str
    plugins: tuple[dict, ...]
    components: tuple[dict, ...]  # kind, instance name, plugin name
    grid: dict
    laptime: float
    sector_times: tuple[float, ...]
    parameters: tuple[Parameter, ...]
    solver: SolverStats
    track: TrackData
    s: np.ndarray
    t: np.ndarray
    trajectory: dict[str, Series]  # states, controls, algebraics and outputs by name
    groups: dict[str, tuple[str, ...]]  # which trajectory names are states, controls, algebraics, outputs
    mesh: dict[str, np.ndarray]  # s and states at the mesh points (N + 1, closed)
    warm_start: dict[str, np.ndarray]  # decision vector (physical) and multipliers, for --init
    checks: dict = attrs.field(factory=dict)  # physics guard rails (aerokit.core.ocp.checks), plain values
    #: d(objective)/d(value) of the config values named in [sensitivities] (aerokit.core.studies.sensitivity)
    value_sensitivities: tuple[ValueSensitivity, ...] = ()
    #: physically valid (aerokit.core.ocp.checks: friction, wheel loads, grip usage, re-integration)
    valid: bool = True
    invalid_reason: str = ""  # why not, "; "-separated
    #: (N,) the error estimate of each mesh interval (aerokit.core.ocp.checks.interval_error), or None
    interval_error: np.ndarray | None = None
    #: the rounds of an adaptive mesh, in order: intervals, laptime_s, iterations, wall_time_s,
    #: max_estimate, split, merged (the refinement decided after that round's solve), success
    refinement: tuple[dict, ...] = ()
    #: time integrals over the lap of the outputs declared ``integrate`` (aerokit.core.ocp.sample.lap_integrals):
    #: {name: {"net", "positive", "negative", "unit", "description"}}
    integrals: dict = attrs.field(factory=dict)
    #: the lap summaries the components declared (a powertrain's energy, a device's integrated
    #: output, a state's start, end and extremes), in the order declared
    summaries: tuple[LapSummary, ...] = ()
    #: each component state's closure, start, bounds and end bounds and the key that set them
    #: (aerokit.core.ocp.states.state_records)
    component_states: tuple[dict, ...] = ()
    #: each control law: its device, control, family, inputs, the law drawn over its one or two
    #: most effective signals and how closely the control follows it (aerokit.core.ocp.law_records)
    laws: tuple[dict, ...] = ()

    @classmethod
    def of(cls, solution: Solution, provenance: Provenance, *, solver: SolverStats, grid: dict, track: TrackData,
           value_sensitivities: tuple[ValueSensitivity, ...] = ()) -> "Result":
        """The result of a run from its solved lap, where it came from and how it was solved."""
        return cls(**attrs.asdict(solution, recurse=False), **attrs.asdict(provenance, recurse=False), solver=solver,
                   grid=grid, track=track, value_sensitivities=value_sensitivities)

    def summaries_of(self) -> dict[str, dict[str, dict]]:
        """The lap summaries by component, then name: {"label", "value", "unit", "description"}."""
        out: dict[str, dict[str, dict]] = {}
        for s in self.summaries:
            out.setdefault(s.component, {})[s.name] = {"label": s.label, "value": s.value, "unit": s.unit,
                                                       "description": s.description}
        return out

    @property
    def success(self) -> bool:
        """IPOPT converged and the solution is physically valid: only then is the lap time one."""
        return self.solver.success and self.valid

    def parameter(self, name: str) -> Parameter:
        for p in self.parameters:
            if p.name == name:
                return p
        raise KeyError(name)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.trajectory[name].values

    def __repr__(self) -> str:
        state = "success" if self.success else ("not physically valid" if self.solver.success else "not converged")
        optimised = ", ".join(f"{p.name} = {p.value:.4g}" + (f" {p.unit}" if p.unit not in ("", "-") else "")
                              for p in self.parameters if p.optimise)
        return (f"<Result {self.track.name}: lap {self.laptime:.3f} s, {state}; {len(self.s)} points over "
                f"{self.track.length:.0f} m (step {self.grid.get('step', float('nan')):.3g} m); "
                f"{self.solver.iterations} iterations, {self.solver.wall_time:.1f} s"
                + (f"; optimised: {optimised}" if optimised else "") + ">")

    def _metadata(self) -> dict[str, Any]:
        """What a table of this result carries besides its columns (plain values)."""
        return {"track": self.track.name, "track_length_m": self.track.length, "laptime_s": self.laptime,
                "success": self.success, "converged": self.solver.success, "physically_valid": self.valid,
                "config_source": self.config_source, "created_utc": self.created_utc,
                "aerokit_version": self.aerokit_version, "grid_step_m": self.grid.get("step")}

    def to_pandas(self, *, angles: str = "rad"):
        """One ``pandas.DataFrame`` over distance: index ``s`` (m), a column per quantity: ``t``, the
        derived ``speed``, ``x``, ``y``, ``kappa``, ``kappa_path``, ``g_long``, ``g_lat``, then the
        trajectory (:mod:`.columns`). Every angle is in ``angles`` (``"rad"``, or ``"deg"``; also
        inside units such as ``rad/s``), a dimensionless unit is ``1``. ``df.attrs["units"]`` and
        ``df.attrs["long_names"]`` give each column's unit and description (the index's under
        ``"s"``); ``df.attrs["parameters"]`` the design parameters (value, unit, bounds, sensitivity,
        in the same units); ``df.attrs["angle_unit"]`` the angle unit; the other attrs the run's
        headline values. Needs pandas: ``pip install 'aerokit[export]'``."""
        from .columns import table_columns, table_parameters

        pd = import_optional("pandas", "export", "Result.to_pandas()")
        cols = table_columns(self, angles)
        df = pd.DataFrame({k: v[0] for k, v in cols.items()}, index=pd.Index(np.asarray(self.s), name="s"))
        df.attrs = {"units": {"s": "m", **{k: v[1] for k, v in cols.items()}},
                    "long_names": {"s": "distance along the centre line", **{k: v[2] for k, v in cols.items()}},
                    "angle_unit": angles, "parameters": table_parameters(self, angles), **self._metadata()}
        return df

    def to_xarray(self, *, angles: str = "rad"):
        """An ``xarray.Dataset``: every column of :meth:`to_pandas` over the dimension ``s`` (m), and
        the design parameters over the dimension ``parameter`` (``parameter_value``, ``_lower``,
        ``_upper``, ``_sensitivity``; units in the coordinate ``parameter_unit``), angles in
        ``angles``. Each variable has the attributes ``units`` and ``long_name``; the dataset's
        attributes are the run's headline values and ``angle_unit``. Needs xarray:
        ``pip install 'aerokit[notebook]'``."""
        from .columns import table_columns, table_parameters

        xr = import_optional("xarray", "notebook", "Result.to_xarray()")
        ds = xr.Dataset(
            {k: ("s", values, {"units": unit, "long_name": description})
             for k, (values, unit, description) in table_columns(self, angles).items()},
            coords={"s": ("s", np.asarray(self.s), {"units": "m", "long_name": "distance along the centre line"})})
        params = table_parameters(self, angles)
        for what, key, long_name in (
                ("value", "value", "value at the optimum"),
                ("lower", "lower", "lower bound (-inf: none)"),
                ("upper", "upper", "upper bound (inf: none)"),
                ("sensitivity", "sensitivity_s_per_unit",
                 "d(objective)/d(value) at the optimum, s per unit of the parameter")):
            ds[f"parameter_{what}"] = ("parameter", np.asarray([p[key] for p in params.values()], float),
                                       {"long_name": long_name})
        ds = ds.assign_coords(parameter=("parameter", list(params)),
                              parameter_unit=("parameter", [p["unit"] for p in params.values()]),
                              parameter_optimised=("parameter", [p["optimised"] for p in params.values()]))
        # netCDF attributes have no booleans and no null: 0/1 and ""
        meta = {**self._metadata(), "angle_unit": angles}
        ds.attrs = {k: ("" if v is None else int(v) if isinstance(v, bool) else v) for k, v in meta.items()}
        return ds

    def save(self, path, *, overwrite: bool = False):
        """Write this result to ``path`` as a result file (docs/results-format.md), atomically, with
        the writer ``aerokit run`` uses; an existing file is replaced only if ``overwrite``
        (else OutputError). Returns the path; ``aerokit.read_result`` reads it back."""
        from .hdf5_write import write_result

        return write_result(self, path, overwrite=overwrite)

    def export(self, path, fmt: str | None = None, *, angles: str = "rad", overwrite: bool = False):
        """Write the table of :meth:`to_pandas` to ``path`` as ``fmt`` ("csv" or "parquet"; default
        from the suffix), as ``aerokit export`` does: a CSV of numbers with its units in
        ``NAME.units.json`` beside it, or a Parquet file with ``s`` as its index. Atomic; an
        existing file is replaced only if ``overwrite``. Returns the path."""
        from pathlib import Path

        from .export import write_table

        if fmt is None:
            fmt = {".csv": "csv", ".parquet": "parquet", ".pq": "parquet"}.get(Path(path).suffix.lower())
            if fmt is None:
                raise ValueError(f"{path}: give fmt='csv' or 'parquet' (its suffix says neither)")
        return write_table(self, path, fmt, overwrite=overwrite, angles=angles)

    def _repr_html_(self) -> str:
        """A compact table for notebooks: lap, status, validity, solver figures, track, setup."""
        from .display import result_html

        return result_html(self)

    def summary(self) -> dict[str, Any]:
        """The headline numbers, as plain data (what ``aerokit show --json`` prints)."""
        v = self.trajectory["vx"].values
        return {
            "laptime_s": self.laptime,
            "success": self.success,
            "converged": self.solver.success,
            "physically_valid": self.valid,
            "invalid_reason": self.invalid_reason,
            "return_status": self.solver.return_status,
            "iterations": self.solver.iterations,
            "wall_time_s": self.solver.wall_time,
            "solve_time_s": self.solver.solve_time,
            "build_time_s": self.solver.build_time,
            "objective": self.solver.objective,
            "track": self.track.name,
            "track_length_m": self.track.length,
            "grid_step_m": self.grid.get("step"),
            "mesh": {"kind": self.grid.get("mesh", "uniform"), "intervals": self.grid.get("intervals"),
                     "min_step_m": self.grid.get("min_step"), "max_step_m": self.grid.get("max_step"),
                     "rounds": [dict(r) for r in self.refinement] or None},
            "n_variables": self.solver.n_variables,
            "n_constraints": self.solver.n_constraints,
            "sector_times_s": list(self.sector_times),
            "max_speed_kmh": float(np.max(v) * 3.6),
            "min_speed_kmh": float(np.min(v) * 3.6),
            "parameters": {p.name: {"value": p.value, "unit": p.unit, "optimised": p.optimise,
                                    "sensitivity_s_per_unit": p.sensitivity}
                           for p in self.parameters},
            "checks": dict(self.checks),
            "summaries": self.summaries_of(),
            "component_states": [{k: None if isinstance(v, float) and not math.isfinite(v) else v
                                  for k, v in x.items()} for x in self.component_states],  # JSON has no inf
            "laws": [{k: v for k, v in x.items() if not isinstance(v, np.ndarray)} for x in self.laws],
            "value_sensitivities": {v.key: {"value": v.value, "sensitivity_s_per_unit": v.sensitivity,
                                            "step": v.step, "error": v.error} for v in self.value_sensitivities},
        }
