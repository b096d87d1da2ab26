"""Several configurations solved in turn and compared (the study's Tables 6 and 7)."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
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

@attrs.frozen(kw_only=True)
class StudyEntry:
    config: str
    output: Path
    result: Result | None
    error: str | None = None
    warm_started_from: str | None = None


def run_study(configs: Sequence[Path], plugins: PluginSet, out_dir: Path, *, warm_start: bool = True,
              overwrite: bool = False, on_start: Callable[[str, str | None], None] | None = None,
              progress=None, on_stage=None, local=None, overrides: Mapping | None = None,
              origin: str = "override") -> list[StudyEntry]:
    """Solve each config; each later one starts from the fastest converged result so far.
    ``overrides``: values set in each config by key path (messages name them ``origin``).

    Every output is claimed (:func:`claim_output`: writable, not there unless ``overwrite``, not
    being written by another process) before the first solve and held until the last is written."""
    cfgs = [load_config(c, plugins.registry) for c in configs]  # every config checked before any solve
    if overrides:
        cfgs = [c.with_values(overrides, origin=origin) for c in cfgs]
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
