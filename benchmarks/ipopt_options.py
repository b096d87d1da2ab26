"""IPOPT options measured on one problem: iterations, time per iteration, IPOPT time, lap time.

    python benchmarks/ipopt_options.py [CONFIG] [--runs 3] [--only NAME,...]

Each variant is CONFIG with extra `[solver.options]` (or, for a body that starts with a table
header, whole TOML tables), solved in a fresh process by `aerokit run`. Writes the section "ipopt_options_<config>" of BENCHMARKS.md with
medians over the runs. The default column is aerokit's shipped choice (MUMPS with the AMF
ordering, monotone barrier from mu_init 1e-3, iterative refinement to a residual ratio of 1e-7,
the multipliers' step that minimises dual infeasibility, IPOPT's defaults otherwise);
"ipopt_own" puts IPOPT's own refinement and multiplier step back, "mumps_auto" MUMPS's own
ordering.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _md import write_section  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
VARIANTS = {
    "default": ("aerokit's choice", ""),
    "ipopt_own": ("IPOPT's own refinement and multiplier step", 'residual_ratio_max = 1e-10\nalpha_for_y = "primal"'),
    "no_refinement": ("min_refinement_steps = 0", "min_refinement_steps = 0"),
    "inertia_free": ("inertia-free curvature test", "neg_curv_test_tol = 1e-12"),
    "pivtol_1e-8": ("mumps_pivtol = 1e-8", "mumps_pivtol = 1e-8"),
    "no_mumps_scaling": ("MUMPS scaling off", "mumps_permuting_scaling = 0\nmumps_scaling = 0"),
    "metis": ("MUMPS METIS ordering", "mumps_pivot_order = 5"),
    "amf": ("MUMPS AMF ordering", "mumps_pivot_order = 2"),
    "mumps_auto": ("MUMPS chooses its ordering (IPOPT's default)", "mumps_pivot_order = 7"),
    "bound_push_1e-4": ("bound_push = bound_frac = 1e-4", "bound_push = 1e-4\nbound_frac = 1e-4"),
    "spral": ("SPRAL instead of MUMPS", '[solver]\nlinear_solver = "spral"'),
    "residual_1e-7": ("iterative refinement stops at residual ratio 1e-7 (IPOPT: 1e-10)", "residual_ratio_max = 1e-7"),
    "alpha_y_min_dual": ("multiplier step that minimises dual infeasibility", 'alpha_for_y = "min-dual-infeas"'),
    "residual_alpha_y": ("both of the above", 'residual_ratio_max = 1e-7\nalpha_for_y = "min-dual-infeas"'),
}


def run_variant(config: Path, body: str, tmp: Path, tag: str, table: str = "solver.options") -> dict | None:
    """Solve CONFIG extended by ``body`` (TOML lines of ``table``; an empty table: whole TOML tables)."""
    from aerokit import read_result

    cfg = tmp / f"{tag}.toml"
    head = f"[{table}]\n" if table else ""
    cfg.write_text(f'extends = "{config.resolve().as_posix()}"\n{head}{body}\n')
    out = tmp / f"{tag}.h5"
    proc = subprocess.Popen([sys.executable, "-m", "aerokit", "run", str(cfg), "-o", str(out), "--overwrite", "-q"],
                            cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, _, usage = os.wait4(proc.pid, 0)  # this child's own CPU times and peak memory
    proc.returncode = 0
    if not out.exists():
        return None
    r = read_result(out)
    s = r.solver
    return {"iterations": s.iterations, "ipopt_s": s.solve_time, "per_it": s.solve_time / max(s.iterations, 1),
            "lap": r.laptime, "ok": s.success, "wall_s": s.wall_time, "n_g": s.n_constraints,
            "user_s": usage.ru_utime, "sys_s": usage.ru_stime, "peak_mb": usage.ru_maxrss / 1024.0}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("config", nargs="?", default=str(ROOT / "configs" / "quickstart.toml"))
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--only", default=",".join(VARIANTS))
    args = ap.parse_args()
    os.environ.setdefault("AEROKIT_TRACK_PATH", str(ROOT.parent / "shared" / "tracks"))
    config = Path(args.config)
    names = args.only.split(",")
    rows = {n: [] for n in names}
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.runs):  # interleaved, so slow phases of the machine hit every variant
            for n in names:
                body = VARIANTS[n][1]
                res = run_variant(config, body, Path(tmp), f"{n}-{i}", table="" if body.startswith("[") else
                                  "solver.options")
                rows[n].append(res)
                print(n, i, res, flush=True)
    lines = [f"## IPOPT options: {config.name}", "",
             f"Written by `python benchmarks/ipopt_options.py {config.name} --runs {args.runs}`: each variant is "
             "the configuration with extra `[solver.options]`, a fresh `aerokit run`; medians over the runs, which "
             "interleave the variants.", "",
             "| variant | options | iterations | IPOPT (s) | per iteration (s) | vs default | lap time (s) | converged |",
             "|---|---|---|---|---|---|---|---|"]
    med = {}
    for n in names:
        ok = [r for r in rows[n] if r]
        if not ok:
            lines.append(f"| {n} | `{VARIANTS[n][1]}` | failed | | | | | no |")
            continue
        med[n] = {k: statistics.median(r[k] for r in ok) for k in ("iterations", "ipopt_s", "per_it", "lap")}
    base = med.get("default", {}).get("ipopt_s")
    for n in names:
        if n not in med:
            continue
        m = med[n]
        ratio = f"{m['ipopt_s'] / base:.2f}x" if base else ""
        opts = VARIANTS[n][1].replace("\n", "; ") or "-"
        lines.append(f"| {n} | `{opts}` | {m['iterations']:.0f} | {m['ipopt_s']:.1f} | {m['per_it']:.3f} | {ratio} | "
                     f"{m['lap']:.3f} | {sum(bool(r and r['ok']) for r in rows[n])}/{len(rows[n])} |")
    write_section(f"ipopt_options_{config.stem}", lines)


if __name__ == "__main__":
    main()
