"""What a cold run costs end to end, and how much of it is outside IPOPT.

    python benchmarks/run_cost.py [CONFIG ...] [--runs 3] [--baseline REV]

Each run is a fresh `aerokit run CONFIG -q` process (default: configs/paper/c1.toml). From its
result file and the process's own wall time the script splits the run into: IPOPT (every
stage), before IPOPT (problem, IPOPT setup and initial guess: the result's build time), after
IPOPT (sampling the solution) and the rest of the process (imports, configuration, plugin
loading, the checks between the collocation points, sensitivities, writing the file, the
console summary).
The sources are byte-compiled first (as an installed package is), so that no run pays for
compiling them (this matters where PYTHONDONTWRITEBYTECODE is set).
With ``--baseline REV`` every run of the working tree is followed by one of aerokit as it was at
the git revision REV, the two interleaved (aerokit/ is checked out at REV for those runs and put
back after each; it must have no uncommitted changes), and the section gives their ratios.
Writes the "run_cost" section of BENCHMARKS.md with medians over the runs.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _md import write_section  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def one_run(config: Path, out: Path) -> dict | None:
    from aerokit import read_result

    cmd = [sys.executable, "-m", "aerokit", "run", str(config), "-o", str(out), "--overwrite", "-q"]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode != 0 or not out.exists():
        print(proc.stderr[-2000:], file=sys.stderr)
        return None
    r = read_result(out)
    s = r.solver
    return {"wall": wall, "ipopt": s.solve_time, "before": s.build_time,
            "after": s.wall_time - s.build_time - s.solve_time, "process": wall - s.wall_time,
            "outside": wall - s.solve_time, "iterations": s.iterations, "lap": r.laptime,
            "status": s.return_status}


def byte_compile() -> None:
    """Byte-compile aerokit and the contributed plugins (quietly), as an installed package is."""
    import compileall

    for where in (ROOT / "aerokit", ROOT / "plugins_contrib"):
        compileall.compile_dir(str(where), quiet=2)


def _git(*args: str) -> str:
    return subprocess.run(["git", *args], cwd=ROOT, check=True, capture_output=True, text=True).stdout


class Revision:
    """aerokit/ as it was at ``rev``, checked out in place for a run and put back after it."""

    def __init__(self, rev: str):
        if _git("status", "--porcelain", "--", "aerokit").strip():
            sys.exit("run_cost.py --baseline: aerokit/ has uncommitted changes; commit or stash them first")
        self.rev = _git("rev-parse", "--short", rev).strip()

    def __enter__(self):
        _git("checkout", self.rev, "--", "aerokit")
        byte_compile()
        return self

    def __exit__(self, *exc):
        _git("checkout", "HEAD", "--", "aerokit")
        _git("clean", "-fdq", "--", "aerokit")  # files only the revision had
        byte_compile()
        return False


def _median_row(name: str, runs: list[dict], n: int) -> str:
    def med(k):
        return statistics.median(r[k] for r in runs)

    ok = sum(r["status"] == "Solve_Succeeded" for r in runs)
    return (f"| {name} | {med('iterations'):.0f} | {med('wall'):.1f} | {med('ipopt'):.1f} | "
            f"{med('outside'):.2f} | {med('before'):.2f} | {med('after'):.2f} | {med('process'):.2f} | "
            f"{runs[0]['lap']:.3f} | {ok}/{n} |")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("configs", nargs="*", type=Path, default=[ROOT / "configs" / "paper" / "c1.toml"])
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--baseline", metavar="REV", help="also run aerokit at this git revision, interleaved")
    args = ap.parse_args()
    os.environ.setdefault("AEROKIT_TRACK_PATH", str(ROOT.parent / "shared" / "tracks"))
    base = Revision(args.baseline) if args.baseline else None
    byte_compile()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for cfg in args.configs:
            runs, base_runs = [], []
            for i in range(args.runs):
                r = one_run(cfg, Path(tmp) / f"run{i}.h5")
                print(cfg.name, i, r, flush=True)
                if r is not None:
                    runs.append(r)
                if base is not None:
                    with base:
                        r = one_run(cfg, Path(tmp) / f"base{i}.h5")
                    print(cfg.name, i, base.rev, r, flush=True)
                    if r is not None:
                        base_runs.append(r)
            rows.append((cfg, runs, base_runs))
    names = " ".join(c.resolve().relative_to(ROOT).as_posix() for c in args.configs)
    against = f" --baseline {args.baseline}" if base else ""
    lines = ["## A cold run end to end", "",
             f"Written by `python benchmarks/run_cost.py {names} --runs {args.runs}{against}`: each run a fresh "
             "`aerokit run -q` process, the sources byte-compiled first; medians. Before IPOPT: the problem, IPOPT's "
             "setup and the initial guess (the result's build time); after: sampling the solution; the rest of the "
             "process: imports, configuration, plugins, the checks between the collocation points, sensitivities, "
             "writing the result and the console summary. Outside IPOPT is the process's wall time less IPOPT's."
             + (f" Each run of this aerokit was followed by one of aerokit at {base.rev}, interleaved." if base else ""),
             "", "| config | iterations | wall (s) | IPOPT (s) | outside IPOPT (s) | before (s) | after (s) | "
             "rest of the process (s) | lap (s) | converged |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for cfg, runs, base_runs in rows:
        for name, got in ((cfg.name, runs), (f"{cfg.name} at {base.rev}" if base else "", base_runs)):
            if got:
                lines.append(_median_row(name, got, args.runs))
            elif name:
                lines.append(f"| {name} | failed | | | | | | | | 0/{args.runs} |")
    if base and any(r and b for _, r, b in rows):
        lines += ["", f"Ratios, this aerokit over {base.rev} (medians):", "",
                  "| config | wall | IPOPT | outside IPOPT | before | after | rest of the process |",
                  "|---|---|---|---|---|---|---|"]
        for cfg, runs, base_runs in rows:
            if runs and base_runs:
                cells = " | ".join(f"{statistics.median(r[k] for r in runs) / statistics.median(b[k] for b in base_runs):.2f}"
                                   for k in ("wall", "ipopt", "outside", "before", "after", "process"))
                lines.append(f"| {cfg.name} | {cells} |")
    write_section("run_cost", lines)


if __name__ == "__main__":
    main()
