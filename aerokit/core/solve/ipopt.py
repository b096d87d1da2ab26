"""Solving the NLP with IPOPT: options, progress and interruption (the stages a run solves: :mod:`.strategy`)."""

from __future__ import annotations

import logging
import math
import os
import re
import signal
import stat
import threading
import time
from collections.abc import Callable
from pathlib import Path

import attrs
import casadi as ca
import numpy as np

from ..config import ipopt_options
from ..config.ipopt_options import LocalOptions
from ..config.schema import SolverConfig
from ..contract.errors import Interrupted, LocalOptionError, SolverStartFailed
from ..ocp.assembler import NLPProblem
from ..ocp.native_output import to_log
from ..ocp.structured import FunctionCache, mx_functions
from ..results.record import SolveStage
from . import native_libs

_log = logging.getLogger("aerokit.solve")


@attrs.frozen(kw_only=True)
class Progress:
    """What the progress callback receives after every IPOPT iteration."""

    stage: str
    iteration: int
    objective: float
    infeasibility: float
    elapsed: float


class _IterationCallback(ca.Callback):
    def __init__(self, name: str, nlp_sizes: tuple[int, int], prob: NLPProblem, report, should_stop):
        ca.Callback.__init__(self)
        self.nx, self.ng = nlp_sizes
        self.prob = prob
        self.report = report
        self.should_stop = should_stop
        self.iteration = -1
        self.lbg = prob.lbg
        self.ubg = prob.ubg
        self.construct(name, {})

    def get_n_in(self):
        return ca.nlpsol_n_out()

    def get_n_out(self):
        return 1

    def get_name_in(self, i):
        return ca.nlpsol_out(i)

    def get_name_out(self, i):
        return "ret"

    def get_sparsity_in(self, i):
        n = ca.nlpsol_out(i)
        if n == "f":
            return ca.Sparsity.scalar()
        if n in ("x", "lam_x"):
            return ca.Sparsity.dense(self.nx)
        if n in ("g", "lam_g"):
            return ca.Sparsity.dense(self.ng)
        return ca.Sparsity(0, 0)

    def eval(self, arg):
        self.iteration += 1
        names = [ca.nlpsol_out(i) for i in range(ca.nlpsol_n_out())]
        d = dict(zip(names, arg))
        g = np.asarray(d["g"]).reshape(-1)
        inf = float(np.max(np.maximum(self.lbg - g, 0) + np.maximum(g - self.ubg, 0), initial=0.0))
        self.report(self.iteration, float(d["f"]), inf)
        return [1 if self.should_stop() else 0]


class Solver:
    """IPOPT on a transcribed problem; built once, solved as often as needed (cold or warm)."""

    def __init__(self, prob: NLPProblem, cfg: SolverConfig, *, verbose: bool = False,
                 progress: Callable[[Progress], None] | None = None, deadline: float | None = None,
                 cache: FunctionCache | None = None, local: LocalOptions | None = None):
        """``cache``: reuse the functions of an identically structured problem built before (sweeps).

        ``local``: the options of this machine (HSL library, IPOPT log), never a configuration's.
        """
        self.prob = prob
        self.cfg = cfg
        self.local = local or LocalOptions()
        self.verbose = verbose
        self.progress = progress
        self.deadline = deadline
        native_libs.apply_allocator(cfg.allocator)
        native_libs.set_blas_threads(cfg.blas_threads)
        t0 = time.perf_counter()
        if cache is None:
            self.evaluator = prob.structured.evaluator(compile_code=cfg.compile)
            self.nlp, self.derivatives = mx_functions(self.evaluator)
        else:
            self.evaluator, self.nlp, self.derivatives = cache.get(prob.structured, cfg.compile)
        self.build_time = time.perf_counter() - t0
        self._stop = threading.Event()
        self._signal = signal.SIGINT
        self._stage = ""
        self._t_stage = 0.0

    def _options(self, warm: bool, max_iter: int, entry: bool = False) -> dict:
        c = self.cfg
        ip = {"tol": c.tol, "constr_viol_tol": c.constr_viol_tol, "max_iter": max_iter,
              "linear_solver": c.linear_solver, "print_level": 5 if self.verbose else 0,
              "mu_strategy": c.mu_strategy, "mu_init": c.mu_init, "sb": "yes",
              # aerokit's choices (docs/solve-speed.md): iterative refinement stops at a residual ratio of
              # 1e-7 (IPOPT: 1e-10), the multipliers' step minimises the dual infeasibility
              "residual_ratio_max": 1e-7, "alpha_for_y": "min-dual-infeas"}
        if c.linear_solver == "mumps":
            # MUMPS orders the KKT matrix by AMF (2), except in a constraint's relaxed stage, whose nearly
            # singular matrices keep MUMPS's own choice (7); a configuration's option overrides both
            ip["mumps_pivot_order"] = 7 if entry else 2
        if warm:
            ip.update({"warm_start_init_point": "yes", "mu_strategy": "monotone", "mu_init": c.warm_mu_init,
                       "warm_start_bound_push": 1e-6, "warm_start_mult_bound_push": 1e-6,
                       "warm_start_slack_bound_push": 1e-6})
        if self.deadline is not None:
            ip["max_wall_time"] = max(self.deadline - time.time(), 1.0)
        ip.update(ipopt_options.for_ipopt(c.options))
        ip.update(self.local.ipopt(c.linear_solver))
        ip["option_file_name"] = ""  # never read an ipopt.opt from the working directory
        return ip

    def _on_signal(self, signum, _frame):
        self._signal = signum
        self._stop.set()  # IPOPT stops at the end of its current iteration

    def _report(self, iteration, objective, infeasibility):
        if self.progress is not None:
            self.progress(Progress(stage=self._stage, iteration=iteration, objective=objective,
                                   infeasibility=infeasibility, elapsed=time.perf_counter() - self._t_stage))

    def solve(self, *, stage: str, w0: np.ndarray, lbx: np.ndarray, ubx: np.ndarray, lbg: np.ndarray,
              ubg: np.ndarray, lam_x0: np.ndarray | None = None, lam_g0: np.ndarray | None = None,
              max_iter: int | None = None, extra_options: dict | None = None, entry: bool = False):
        """Run IPOPT once (``entry``: a constraint's relaxed stage, a way in). Returns (x, lam_x,
        lam_g, SolveStage, history)."""
        warm = lam_x0 is not None
        ipopt = self._options(warm, self.cfg.max_iter if max_iter is None else max_iter, entry)
        ipopt.update(extra_options or {})
        opts = {"ipopt": ipopt,
                # every derivative IPOPT needs is given; the nlp function itself (compiled stage functions) has none
                "print_time": False, "calc_lam_p": False, "no_nlp_grad": True, **self.derivatives}
        safe = re.sub(r"[^A-Za-z0-9]+", "_", stage).strip("_") or "stage"
        cb = _IterationCallback(f"progress_{safe}", (self.prob.n_w, self.prob.n_g), self.prob, self._report,
                                self._stop.is_set)
        cb.lbg, cb.ubg = lbg, ubg
        opts["iteration_callback"] = cb
        solver = ca.nlpsol(f"aerokit_{safe}", "ipopt", self.nlp, opts)
        args = {"x0": w0, "lbx": lbx, "ubx": ubx, "lbg": lbg, "ubg": ubg}
        if warm:
            args["lam_x0"], args["lam_g0"] = lam_x0, lam_g0
        self._stage = stage
        self._t_stage = time.perf_counter()
        previous = {}  # Ctrl-C and SIGTERM stop IPOPT cleanly (a signal the process ignores stays ignored)
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                if signal.getsignal(sig) is not signal.SIG_IGN:
                    previous[sig] = signal.signal(sig, self._on_signal)
        try:
            with to_log(_log):
                sol = solver(**args)
        finally:
            for sig, handler in previous.items():
                signal.signal(sig, signal.SIG_DFL if handler is None else handler)
        wall = time.perf_counter() - self._t_stage
        st = solver.stats()
        # IPOPT's iter_count is set only when IPOPT ends a solve it started: after a failed start it
        # is uninitialised memory. The callback runs at every iteration from 0 on (and a few more
        # times in the restoration phase), so it bounds the count and tells whether IPOPT started.
        calls = cb.iteration + 1
        count = st.get("iter_count")
        iterations = count if isinstance(count, int) and 0 <= count < max(calls, 1) else max(calls - 1, 0)
        if self._stop.is_set():
            who = "the user" if self._signal == signal.SIGINT else signal.Signals(self._signal).name
            raise Interrupted(f"stopped by {who} during {stage} after {iterations} iterations", self._signal)
        status = st.get("return_status", "unknown")
        if cb.iteration < 0:
            raise SolverStartFailed(self._start_failure(stage, status))
        it = st.get("iterations", {})
        history = {k: np.asarray(it.get(k, []), float) for k in ("obj", "inf_pr", "inf_du", "mu")}
        stage_rec = SolveStage(name=stage, return_status=status, success=bool(st.get("success", False)),
                               iterations=iterations, wall_time=wall,
                               objective=float(sol["f"]),
                               function_time=float(sum(v for k, v in st.items() if k.startswith("t_wall_nlp_"))),
                               options={k: v for k, v in opts["ipopt"].items()
                                                                   if isinstance(v, (int, float, str))})
        return (np.asarray(sol["x"]).reshape(-1), np.asarray(sol["lam_x"]).reshape(-1),
                np.asarray(sol["lam_g"]).reshape(-1), stage_rec, history)

    def _start_failure(self, stage: str, status: str) -> str:
        msg = f"IPOPT stopped before its first iteration ({status}, stage {stage})"
        lib = self.cfg.linear_solver
        if status == "Invalid_Option" and lib.startswith("ma"):
            where = (f"{self.local.hsl_library}" if self.local.hsl_library is not None else
                     f"{ipopt_options.system_hsl_library()} (found in the system's library folders; none given "
                     f"with --hsl-library or {ipopt_options.HSL_LIBRARY_ENV})")
            return (f"{msg}: solver.linear_solver = {lib!r} needs the HSL library, and IPOPT could not load it "
                    f"from {where}. Give the path of a library that provides {lib.upper()} (docs/security.md), "
                    "or use linear_solver = \"mumps\"")
        if status == "Invalid_Option":
            return f"{msg}: IPOPT refused one of its options ({self.cfg.options or 'none from [solver.options]'})"
        return f"{msg}: the problem could not be set up (solver.linear_solver = {lib!r})"

    def primal_infeasibility(self, w: np.ndarray, lbg: np.ndarray, ubg: np.ndarray) -> float:
        _, g = self.evaluator.f_g(w)
        return float(np.max(np.maximum(lbg - g, 0) + np.maximum(g - ubg, 0), initial=0.0))


# --- IPOPT's own log (--ipopt-log, sweep --ipopt-logs) --------------------------------------------

_LOG_FLAGS = os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW | os.O_CLOEXEC
_TAIL = 4096  # the end of the log read back: its last line is IPOPT's EXIT line


def check_log_path(path: str | Path) -> Path:
    """``path`` made absolute (its last part not resolved); LocalOptionError if it is a symbolic
    link or not a regular file: IPOPT's log is never written through a link."""
    path = Path(path).expanduser().absolute()
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        return path
    except OSError as exc:
        raise LocalOptionError(f"--ipopt-log: {path}: {exc.strerror}") from None
    if stat.S_ISLNK(st.st_mode):
        raise LocalOptionError(f"--ipopt-log: {path} is a symbolic link; aerokit never writes IPOPT's log through "
                               "one: remove it or give another file name")
    if stat.S_ISDIR(st.st_mode):
        raise LocalOptionError(f"--ipopt-log: {path} is a folder; give a file name")
    if not stat.S_ISREG(st.st_mode):
        raise LocalOptionError(f"--ipopt-log: {path} is not a regular file; give another file name")
    return path


@attrs.frozen
class IpoptLog:
    """IPOPT's log file as aerokit created it: ``path`` (absolute, not resolved) and the file's
    identity, to tell afterwards whether IPOPT wrote it (:meth:`lost`)."""

    path: Path
    identity: tuple[int, int]

    @classmethod
    def create(cls, path: str | Path) -> "IpoptLog":
        """A new, empty log at ``path``, mode 0600, created exclusively without following a link
        (``O_CREAT | O_EXCL | O_NOFOLLOW``): a regular file already there is removed first (its
        name only: a hard link's other names keep their content), anything else is refused."""
        path = check_log_path(path)
        for _ in range(2):
            try:
                fd = os.open(path, _LOG_FLAGS, 0o600)
            except FileExistsError:
                check_log_path(path)  # a link put there meanwhile is refused
                try:
                    os.unlink(path)
                except FileNotFoundError:
                    pass
                except OSError as exc:
                    raise LocalOptionError(f"--ipopt-log: cannot replace {path}: {exc.strerror}") from None
                continue
            except FileNotFoundError:
                raise LocalOptionError(f"--ipopt-log: {path}: the folder {path.parent} does not exist") from None
            except OSError as exc:
                raise LocalOptionError(f"--ipopt-log: cannot create {path}: {exc.strerror}") from None
            st = os.fstat(fd)
            os.close(fd)
            return cls(path, (st.st_dev, st.st_ino))
        raise LocalOptionError(f"--ipopt-log: {path} keeps being created by someone else; give another file name")

    def options(self, local: LocalOptions) -> LocalOptions:
        """``local`` writing IPOPT's log to this file."""
        return attrs.evolve(local, ipopt_log=self.path)

    def lost(self) -> str | None:
        """Why the file is not IPOPT's whole log of the solves since :meth:`create`, or None:
        gone or replaced, empty, or ending before IPOPT's last ``EXIT:`` line (a full device or
        another write error loses the end of a log without IPOPT saying so)."""
        try:
            st = os.lstat(self.path)
        except OSError:
            return f"IPOPT's log {self.path} is gone: it was removed during the run"
        if stat.S_ISLNK(st.st_mode) or (st.st_dev, st.st_ino) != self.identity:
            return f"IPOPT's log {self.path} was replaced during the run: what is there now is not IPOPT's log"
        if st.st_size == 0:
            return f"IPOPT's log {self.path} is empty: IPOPT could not write it (a full device or a write error)"
        try:
            fd = os.open(self.path, os.O_RDONLY | os.O_NOFOLLOW | os.O_CLOEXEC)
            with os.fdopen(fd, "rb") as fh:
                fh.seek(max(st.st_size - _TAIL, 0))
                tail = fh.read()
        except OSError as exc:
            return f"IPOPT's log {self.path} cannot be read back: {exc.strerror}"
        if not tail.rstrip().rsplit(b"\n", 1)[-1].startswith(b"EXIT:"):  # IPOPT's last line
            return (f"IPOPT's log {self.path} ends before IPOPT's last EXIT line: its end was lost (a full device or "
                    "a write error)")
        return None


def ensure_log(path: Path | None) -> None:
    """Before a run writes IPOPT's log to ``path``: create it (as :meth:`IpoptLog.create`) if it
    is not there, refuse a link; a log already created is appended to, stage after stage."""
    if path is not None and not check_log_path(path).exists():
        IpoptLog.create(path)


def is_finite(x: float) -> bool:
    return x is not None and math.isfinite(x)
