"""Several configurations solved in turn and compared (the study's Tables 6 and 7)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from contextlib import ExitStack
from pathlib import Path

import attrs

from ..results.atomic import claim_output
from ..config.load import load_config
from ..contract.errors import AerokitError, ResultFileError, SolveFailed
from ..results.hdf5 import write_result
from ..host.plugins import PluginSet
from ..results.record import Result
from .run import run

SETUP_PARAMETERS = ("brake_balance", "torque_split", "roll_stiffness_split")


@attrs.frozen(kw_only=True)
class StudyEntry:
    config: str
    output: Path
    result: Result | None
    error: str | None = None
    warm_started_from: str | None = None


def run_study(configs: Sequence[Path], plugins: PluginSet, out_dir: Path, *, warm_start: bool = True,
              overwrite: bool = False, on_start: Callable[[str, str | None], None] | None = None,
              progress=None, on_stage=None, local=None) -> list[StudyEntry]:
    """Solve each config; each later one starts from the fastest converged result so far.

    Every output is claimed (:func:`claim_output`: writable, not there unless ``overwrite``, not
    being written by another process) before the first solve and held until the last is written."""
    cfgs = [load_config(c, plugins.registry) for c in configs]  # every config checked before any solve
    outputs = [out_dir / f"{Path(c).stem}.h5" for c in configs]
    if not overwrite:
        taken = [str(o) for o in outputs if o.exists()]
        if taken:
            raise ResultFileError(f"result files already exist: {', '.join(taken)}; pass --overwrite")
    with ExitStack() as claims:
        for out in outputs:
            claims.enter_context(claim_output(out, overwrite=overwrite))
        return _solve_all(configs, cfgs, outputs, plugins, warm_start=warm_start, overwrite=overwrite,
                          on_start=on_start, progress=progress, on_stage=on_stage, local=local)


def _solve_all(configs, cfgs, outputs, plugins, *, warm_start, overwrite, on_start, progress,
               on_stage, local) -> list[StudyEntry]:
    entries: list[StudyEntry] = []
    for path, cfg, out in zip(configs, cfgs, outputs):
        done = [e for e in entries if e.result is not None and e.result.success]
        init = min(done, key=lambda e: e.result.laptime) if (warm_start and done) else None
        if on_start:
            on_start(str(path), init.config if init else None)
        try:
            res = run(cfg, plugins, command=f"aerokit study {path}", progress=progress, on_stage=on_stage,
                      init=init.result if init else None, local=local)
            err = None
        except SolveFailed as exc:
            res, err = exc.result, str(exc)
        except AerokitError as exc:
            res, err = None, str(exc)
        if res is not None:
            write_result(res, out, overwrite=overwrite)
        entries.append(StudyEntry(config=str(path), output=out, result=res, error=err,
                                  warm_started_from=init.config if init else None))
    return entries


def device_settings(result: Result) -> dict[str, str]:
    """How each device was set: its static angles, or 'active' (with its controls)."""
    out = {}
    controls = result.groups.get("controls", ())
    for comp in result.components:
        if comp["kind"] != "device":
            continue
        name = comp["name"]
        ctrls = [c.split(".", 1)[1] for c in controls if c.startswith(name + ".")]
        params = [p for p in result.parameters if p.name.startswith(name + ".")]
        if ctrls:
            text = "active" if len(ctrls) == 1 else "active (" + ", ".join(ctrls) + ")"
            if params:
                text += ", " + ", ".join(f"{p.name.split('.', 1)[1]} {p.value:.3f}" for p in params)
        else:
            text = ", ".join(f"{p.value:.3f}" for p in params) if params else "-"
        out[name] = text
    return out


def comparison(results: Sequence[tuple[str, Result]]) -> dict:
    """Table 6 and Table 7 as plain data: lap and sector times, deltas to the first, setup."""
    if not results:
        return {"table6": [], "table7": []}
    base = results[0][1]
    t6, t7 = [], []
    for label, r in results:
        d = base.laptime - r.laptime
        t6.append({"configuration": label, "devices": device_settings(r), "sector_times_s": list(r.sector_times),
                   "laptime_s": r.laptime, "delta_s": d, "delta_percent": 100 * d / base.laptime,
                   "success": r.success, "iterations": r.solver.iterations, "wall_time_s": r.solver.wall_time,
                   "status": r.solver.return_status})
        t7.append({"configuration": label,
                   **{k: (r.parameter(k).value if any(p.name == k for p in r.parameters) else None)
                      for k in SETUP_PARAMETERS}})
    return {"table6": t6, "table7": t7}
