"""Lap-time error against wall time, uniform steps against the adaptive mesh (after the paper's
Figure 6), written to BENCHMARKS.md and drawn as a figure.

    python benchmarks/mesh_accuracy.py [CONFIG] [--uniform 20,10,5,2.5] [--adaptive TOL/STEP/ROUNDS[/MAX_STEP],...]
        [--reference-step 1.25 | --reference-lap SECONDS --reference-note TEXT] [--repeat 3] [--reuse]

Every solve is a fresh `aerokit run` process from a cold start (benchmarks/_child.py: peak memory
too); each variant is solved ``--repeat`` times and the table gives medians. A uniform variant is
`[grid] step = S`; an adaptive one `[grid] mesh = "adaptive"`, `tolerance = TOL`, `step = STEP`
(the initial step in a 100 m radius corner and at 5 m/s^2), `max_rounds = ROUNDS`, with every refinement round
in its wall time. The error is against a reference lap: the uniform ``--reference-step`` solved
once here (warm-started from the finest uniform variant's result: only its lap time is used), or
a lap time given with ``--reference-lap`` and a note saying where it comes from. Raw rows go to
benchmarks/data/mesh_<config>.json, the section "mesh_accuracy" (quick start) or
"mesh_accuracy_<config>" to BENCHMARKS.md, the figure to docs/figures/mesh-accuracy-<config>.png.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _md import write_section  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "benchmarks" / "data"
FIGURES = ROOT / "docs" / "figures"


def _grid_table(variant: dict) -> str:
    if variant["kind"] == "uniform":
        return f"[grid]\nstep = {variant['step']}\n"
    return (f'[grid]\nmesh = "adaptive"\ntolerance = {variant["tolerance"]}\nstep = {variant["step"]}\n'
            f'max_rounds = {variant["rounds"]}\n' + (f'max_step = {variant["max_step"]}\n' if "max_step" in variant else ""))


def solve(config: Path, variant: dict, tmp: Path, tag: str, init: Path | None = None) -> dict:
    cfg = tmp / f"{tag}.toml"
    cfg.write_text(f'extends = "{config.resolve().as_posix()}"\n' + _grid_table(variant))
    out, report = tmp / f"{tag}.h5", tmp / f"{tag}.json"
    cmd = [sys.executable, str(ROOT / "benchmarks" / "_child.py"), str(report), "run", str(cfg), "-o", str(out),
           "--overwrite", "--json", "-q"] + (["--init", str(init)] if init else [])
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
    try:
        summary = json.loads(proc.stdout)
        child = json.loads(report.read_text())
    except (json.JSONDecodeError, OSError):
        raise SystemExit(f"{tag} failed:\n{proc.stdout[-2000:]}\n{proc.stderr[-3000:]}") from None
    mesh = summary.get("mesh") or {}
    return {"laptime_s": summary["laptime_s"], "wall_time_s": summary["wall_time_s"],
            "iterations": summary["iterations"], "n_variables": summary["n_variables"],
            "intervals": mesh.get("intervals"), "min_step_m": mesh.get("min_step_m"),
            "max_step_m": mesh.get("max_step_m"), "rounds": len(mesh.get("rounds") or []) or 1,
            "success": summary["success"], "peak_rss_mb": child["peak_rss_mb"], "output": str(out)}


def _variants(args) -> list[dict]:
    out = [{"kind": "uniform", "step": float(s), "name": f"uniform {float(s):g} m"}
           for s in args.uniform.split(",") if s]
    for spec in [a for a in args.adaptive.split(",") if a]:
        tol, step, rounds, *longest = spec.split("/")
        v = {"kind": "adaptive", "tolerance": float(tol), "step": float(step), "rounds": int(rounds),
             "name": f"adaptive tol {float(tol):g}, step {float(step):g} m, <= {int(rounds)} rounds"}
        if longest:
            v["max_step"] = float(longest[0])
            v["name"] += f", max_step {float(longest[0]):g} m"
        out.append(v)
    return out


def _median(rows: list[dict], key: str) -> float:
    return statistics.median(r[key] for r in rows)


def figure(variants: list[dict], ref: float, title: str, path: Path) -> None:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.0, 4.6), dpi=110, layout="constrained")
    ax = fig.subplots()
    uni = [v for v in variants if v["kind"] == "uniform" and v["runs"]]
    ada = [v for v in variants if v["kind"] == "adaptive" and v["runs"]]
    for group, style, name in ((uni, {"marker": "o", "color": "C0", "ls": "-"}, "uniform step"),
                               (ada, {"marker": "s", "color": "C3", "ls": "none"}, "adaptive mesh")):
        x = [_median(v["runs"], "wall_time_s") for v in group]
        y = [max(abs(100 * (_median(v["runs"], "laptime_s") - ref) / ref), 1e-4) for v in group]
        ax.plot(x, y, label=name, **style)
        for v, xi, yi in zip(group, x, y):
            text = f"{v['step']:g} m" if v["kind"] == "uniform" else \
                f"tol {v['tolerance']:g}/{v['step']:g} m/{v['rounds']}" + (f"/max {v['max_step']:g}" if "max_step" in v else "")
            ax.annotate(text, (xi, yi), textcoords="offset points", xytext=(5, 4), fontsize=7)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("wall time of the run (s, median)")
    ax.set_ylabel("lap-time error against the reference (%)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    ax.set_title(title, fontsize=10)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("config", nargs="?", default=str(ROOT / "configs" / "quickstart.toml"))
    ap.add_argument("--uniform", default="20,10,5,2.5")
    ap.add_argument("--adaptive", default="1e-3/20/1,1e-3/10/1,5e-4/10/3,2e-4/5/4")
    ap.add_argument("--reference-step", type=float, default=1.25)
    ap.add_argument("--reference-lap", type=float, default=None)
    ap.add_argument("--reference-note", default="")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--reuse", action="store_true", help="use the stored JSON rows, do not solve")
    ap.add_argument("--note", default="", help="a sentence on how the runs were made (e.g. what shared the machine)")
    args = ap.parse_args()
    os.environ.setdefault("AEROKIT_TRACK_PATH", str(ROOT.parent / "shared" / "tracks"))
    config = Path(args.config)
    DATA.mkdir(exist_ok=True)
    store = DATA / f"mesh_{config.stem}.json"
    if args.reuse:
        data = json.loads(store.read_text())
    else:
        variants = _variants(args)
        with tempfile.TemporaryDirectory() as tmpdir:
            tmp = Path(tmpdir)
            for v in variants:
                v["runs"] = []
                for i in range(args.repeat):
                    tag = f"{v['kind']}-{v['step']:g}-{v.get('tolerance', 0):g}-{v.get('max_step', 0):g}-{i}"
                    row = solve(config, v, tmp, tag)
                    v["runs"].append(row)
                    print(v["name"], i, row["laptime_s"], f"{row['wall_time_s']:.1f} s", flush=True)
            if args.reference_lap is not None:
                reference = {"laptime_s": args.reference_lap, "note": args.reference_note}
            else:
                uniform = [v for v in variants if v["kind"] == "uniform" and v["runs"]]
                finest = min(uniform, key=lambda v: v["step"])["runs"][0]["output"] if uniform else None
                row = solve(config, {"kind": "uniform", "step": args.reference_step}, tmp, "reference",
                            init=Path(finest) if finest else None)
                reference = {**row, "step": args.reference_step,
                             "note": f"uniform {args.reference_step:g} m, solved once, warm-started from the "
                                     "finest uniform variant's result"}
            for v in variants:
                for r in v["runs"]:
                    r.pop("output", None)
            reference.pop("output", None)
        data = {"config": str(config.name), "variants": variants, "reference": reference, "repeat": args.repeat}
        store.write_text(json.dumps(data, indent=1))
    ref = data["reference"]["laptime_s"]
    variants = data["variants"]
    base = next((v for v in variants if v["kind"] == "uniform" and v["step"] == 10.0 and v["runs"]), None)
    t10 = _median(base["runs"], "wall_time_s") if base else None
    section = "mesh_accuracy" if config.stem == "quickstart" else f"mesh_accuracy_{config.stem}"
    fig_path = FIGURES / f"mesh-accuracy-{config.stem}.png"
    try:
        shown = config.relative_to(ROOT)
    except ValueError:
        shown = config
    lines = [f"## Mesh accuracy: {config.name}", "",
             f"Written by `python benchmarks/mesh_accuracy.py {shown} --uniform {args.uniform} --adaptive "
             f"{args.adaptive} --repeat {data['repeat']}`. Each variant is a fresh `aerokit run` from a cold start, "
             + (f"solved {data['repeat']} times; the table gives medians" if data["repeat"] > 1 else "solved once")
             + " (wall time of the whole run, all refinement rounds of an adaptive mesh included). Adaptive variants are written tolerance / initial step "
             "(`grid.step`, the initial step in a 100 m radius corner and at 5 m/s^2) / most rounds, with `min_step` 1 m and `max_step` "
             f"20 m (the defaults) unless the name gives another max_step. Reference: {data['reference']['laptime_s']:.4f} s "
             f"({data['reference'].get('note', '')}). " + args.note,
             "", f"![lap-time error against wall time]({fig_path.relative_to(ROOT).as_posix()})", "",
             "| mesh | intervals | steps (m) | rounds | variables | iterations | wall (s) | vs uniform 10 m | "
             "fastest of the runs (s) | peak memory (MB) | lap time (s) | error (%) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for v in variants:
        runs = [r for r in v["runs"] if r["success"]]
        if not runs:
            lines.append(f"| {v['name']} | | | | | | | | | | | not converged |")
            continue
        wall = _median(runs, "wall_time_s")
        lap = _median(runs, "laptime_s")
        steps = (f"{min(r['min_step_m'] for r in runs):.2f}-{max(r['max_step_m'] for r in runs):.2f}"
                 if runs[0].get("min_step_m") else "")
        lines.append(f"| {v['name']} | {_median(runs, 'intervals'):.0f} | {steps} | {_median(runs, 'rounds'):.0f} | "
                     f"{_median(runs, 'n_variables'):.0f} | {_median(runs, 'iterations'):.0f} | {wall:.1f} | "
                     + (f"{wall / t10:.2f}x" if t10 else "") + f" | {min(r['wall_time_s'] for r in runs):.1f} | "
                     f"{_median(runs, 'peak_rss_mb'):.0f} | {lap:.4f} | "
                     f"{100 * (lap - ref) / ref:+.3f} |" + ("" if len(runs) == len(v["runs"]) else
                                                         f" ({len(v['runs']) - len(runs)} runs failed)"))
    figure(variants, ref, f"{config.stem}: lap-time error against wall time", fig_path)
    write_section(section, lines)


if __name__ == "__main__":
    main()
