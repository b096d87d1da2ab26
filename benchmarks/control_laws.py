"""Control laws against the free schedule: how much of C4's active-aero gain survives when the
wings follow measured signals (docs/control-laws.md).

    python benchmarks/control_laws.py [--track Catalunya] [--step 10] [--others T1,T2,...] [--out DIR]

On ``--track``: C1, C4 open loop (the schedule) and C4 with each law family on every control of
its two devices (each law's weights first fitted to the open-loop lap, then optimised with the
lap, warm from the open-loop solution). Then the law with the fastest lap, fitted again to its
own closed-loop lap and fixed, on each of ``--others``: C1, C4 open loop and C4 with that fixed
law, so that the share of each track's own open-loop gain it keeps is measured. Solves run in
this process (one session); wall times are each solve's own. The section "control-laws" of
BENCHMARKS.md gets the tables, docs/figures/ the figures (the law's curve or surface with the
lap's operating points; the open-loop and the law's wing angle along the lap).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _md import write_section  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
C1, C4 = ROOT / "configs" / "paper" / "c1.toml", ROOT / "configs" / "paper" / "c4.toml"
DEVICES = ("front_wing", "rear_wing")
LAWS = {
    "table in vx (6)": {"form": "table", "inputs": ["vx"], "knots": [6]},
    "table in vx and ay (5 x 4)": {"form": "table", "inputs": ["vx", "ay"], "knots": [5, 4]},
    "linear in vx^2, ax, ay": {"form": "linear", "inputs": ["vx^2", "ax", "ay"]},
    "table in vx and ax (5 x 4)": {"form": "table", "inputs": ["vx", "ax"], "knots": [5, 4]},
}


def _fitted(result, registry, law: dict, fixed: bool = False) -> dict:
    """``devices.NAME.law`` overrides: ``law`` on every control of both devices, its weights fitted to ``result``."""
    from aerokit.core.studies.lawfit import fit_law

    own = {k: v for k, v in law.items() if k != "form"}
    out = {}
    for dev in DEVICES:
        fit = fit_law(result, registry, dev, law["form"], own)
        out[f"devices.{dev}.law"] = {"form": law["form"], **fit.law_table, "fixed": fixed,
                                     "coefficients": {c: list(w) for c, w in fit.weights.items()}}
    return out


def _row(name, r, c1, c4, weights=0) -> dict:
    gain, full = c1.laptime - r.laptime, c1.laptime - c4.laptime
    return {"config": name, "lap_s": r.laptime, "gain_s": gain, "share": gain / full if full else float("nan"),
            "weights": weights, "iterations": r.solver.iterations, "wall_s": r.solver.wall_time,
            "success": bool(r.success), "status": r.solver.return_status}


def _figures(out_dir: Path, open_lap, law_lap, name: str, law: dict) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    files = []
    s = np.asarray(law_lap.s)
    fig, axes = plt.subplots(2, 1, figsize=(11, 5.5), sharex=True)
    for ax, ch in zip(axes, ("rear_wing.aoa", "front_wing.angle_left")):
        ax.plot(np.asarray(open_lap.s), np.asarray(open_lap[ch]), lw=1.0, label="open loop (schedule)")
        ax.plot(s, np.asarray(law_lap[ch]), lw=1.2, label=f"law: {name}")
        ax.set_ylabel(f"{ch} (deg)")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("distance s (m)")
    fig.tight_layout()
    p = out_dir / "law-angles-along-the-lap.png"
    fig.savefig(p, dpi=110)
    plt.close(fig)
    files.append(p.name)
    return files


def _surface(path: Path, open_lap, law_lap, name: str, law: dict) -> None:
    """The rear wing's law over its inputs (a curve, a map, or for more inputs the commanded
    angle against speed coloured by ax), with the lap's operating points and the open-loop angle."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from aerokit import VarSpec
    from aerokit.core.contract.laws import basis_matrix
    from aerokit.core.host.plugins import make_plugin_manager
    from aerokit.core.studies.lawfit import CHANNELS

    cls = make_plugin_manager().registry.get("law", law["form"])
    cfg = cls.Config(**{k: tuple(tuple(x) if isinstance(x, list) else x for x in v) if isinstance(v, list) else v
                        for k, v in law.items() if k not in ("form", "fixed", "coefficients", "controls")})
    fam = cls(config=cfg, control=VarSpec(name="aoa", unit="deg", lower=0.0, upper=30.0))
    w = [law_lap.parameter(f"rear_wing.law.aoa.{c.name}").value for c in fam.coefficients()]
    ins = list(fam.inputs())
    pts = {k: np.asarray(law_lap[CHANNELS[k]], float) for k in ins}
    u = np.asarray(law_lap["rear_wing.aoa"], float)
    fig, ax = plt.subplots(figsize=(7, 5))
    if len(ins) == 1:
        x = np.linspace(pts[ins[0]].min(), pts[ins[0]].max(), 200)
        ax.plot(x, basis_matrix(fam, {ins[0]: x}) @ w, "k-", label="law")
        ax.plot(pts[ins[0]], u, ".", ms=3, alpha=0.5, label="the lap's points (closed loop)")
        ax.plot(np.asarray(open_lap[CHANNELS[ins[0]]]), np.asarray(open_lap["rear_wing.aoa"]), "x", ms=2, alpha=0.3,
                color="grey", label="open loop")
        ax.set_xlabel(ins[0])
        ax.set_ylabel("rear_wing.aoa (deg)")
        ax.legend(fontsize=8)
    elif len(ins) == 2:
        gx, gy = np.meshgrid(np.linspace(pts[ins[0]].min(), pts[ins[0]].max(), 60),
                             np.linspace(pts[ins[1]].min(), pts[ins[1]].max(), 50))
        val = basis_matrix(fam, {ins[0]: gx.ravel(), ins[1]: gy.ravel()}) @ w
        cs = ax.contourf(gx, gy, val.reshape(gx.shape), levels=20, cmap="viridis")
        fig.colorbar(cs, ax=ax, label="rear_wing.aoa (deg)")
        ax.plot(pts[ins[0]], pts[ins[1]], "w.", ms=2, alpha=0.6)
        ax.set_xlabel(ins[0])
        ax.set_ylabel(ins[1])
    else:
        sc = ax.scatter(pts["vx"] if "vx" in pts else pts[ins[0]], u, c=pts["ax"] if "ax" in pts else None, s=6,
                        cmap="coolwarm")
        if "ax" in pts:
            fig.colorbar(sc, ax=ax, label="ax (m/s^2)")
        ax.plot(np.asarray(open_lap["vx"]), np.asarray(open_lap["rear_wing.aoa"]), "x", ms=2, alpha=0.3,
                color="grey", label="open loop")
        ax.set_xlabel("vx (m/s)")
        ax.set_ylabel("rear_wing.aoa commanded by the law (deg)")
        ax.legend(fontsize=8)
    ax.set_title(f"rear-wing angle of attack: {name}", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--track", default="Catalunya")
    ap.add_argument("--step", type=float, default=10.0)
    ap.add_argument("--others", default="Spa,Monza,Silverstone,Hockenheim,Budapest")
    ap.add_argument("--laws", default=";".join(LAWS), help="names of LAWS, separated by ;")
    ap.add_argument("--out", default=str(ROOT / "results" / "control-laws"))
    ap.add_argument("--figures", default=str(ROOT / "docs" / "figures"))
    ap.add_argument("--section", default="control-laws")
    args = ap.parse_args()
    os.environ.setdefault("AEROKIT_TRACK_PATH", str(ROOT.parent / "shared" / "tracks"))
    import aerokit

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    reg = aerokit.default_session().plugins.registry
    base = {"grid.step": args.step, "track.name": args.track}
    if args.track != "Catalunya":
        base["track.sectors"] = []
    t0 = time.perf_counter()
    c1 = aerokit.solve(C1, base)
    c4 = aerokit.solve(C4, base, init=c1)
    rows = [_row("C1 (static wings, optimised)", c1, c1, c4), _row("C4 open loop (schedule)", c4, c1, c4)]
    laps = {}
    surfaces: list[str] = []
    for name in args.laws.split(";"):
        law = LAWS[name]
        sets = _fitted(c4, reg, law)
        n = sum(len(w) for v in sets.values() for w in v["coefficients"].values())
        r = aerokit.solve(C4, {**base, **sets}, init=c4, raise_on_failure=False)
        laps[name] = r
        rows.append(_row(f"C4, {name}", r, c1, c4, n))
        Path(args.figures).mkdir(parents=True, exist_ok=True)
        slug = "".join(ch if ch.isalnum() else "-" for ch in name).strip("-")
        _surface(Path(args.figures) / f"law-{slug}.png", c4, r, name, sets["devices.rear_wing.law"])
        surfaces.append(f"law-{slug}.png")
        print(json.dumps(rows[-1]), flush=True)
    best = min((k for k in laps if laps[k].success), key=lambda k: laps[k].laptime)
    fixed = _fitted(laps[best], reg, LAWS[best], fixed=True)
    Path(args.figures).mkdir(parents=True, exist_ok=True)
    files = _figures(Path(args.figures), c4, laps[best], best, {**LAWS[best], **fixed["devices.rear_wing.law"]})
    cross = []
    for track in [t for t in args.others.split(",") if t]:
        tb = {"grid.step": args.step, "track.name": track, "track.sectors": []}
        a = aerokit.solve(C1, tb)
        b = aerokit.solve(C4, tb, init=a)
        c = aerokit.solve(C4, {**tb, **fixed}, init=b, raise_on_failure=False)
        full, kept = a.laptime - b.laptime, a.laptime - c.laptime
        cross.append({"track": track, "c1": a.laptime, "c4": b.laptime, "law": c.laptime, "full": full, "kept": kept,
                      "share": kept / full if full else float("nan"), "ok": a.success and b.success and c.success,
                      "iterations": c.solver.iterations, "wall_s": c.solver.wall_time})
        print(json.dumps(cross[-1]), flush=True)
    (out / "rows.json").write_text(json.dumps({"rows": rows, "cross": cross, "best": best}, indent=2))
    lines = ["## Control laws", "",
             f"Written by `python benchmarks/control_laws.py --track {args.track} --step {args.step:g}` "
             f"(one run each, in one process; {time.perf_counter() - t0:.0f} s in all). C4's devices with each "
             "law on every control (front left and right angles, rear angle of attack and tilt), the weights "
             "fitted to the open-loop lap, then optimised with the lap, warm from it. Share: of C4's open-loop "
             "gain over C1.", "",
             "| configuration | lap (s) | gain over C1 (s) | share of the open-loop gain | weights | iterations "
             "| wall (s) | status |", "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        share = "" if r["config"].startswith("C1") else f"{100 * r['share']:.0f} %"
        gain = "" if r["config"].startswith("C1") else f"{r['gain_s']:.3f}"
        lines.append(f"| {r['config']} | {r['lap_s']:.3f} | {gain} | {share} | {r['weights'] or ''} | "
                     f"{r['iterations']} | {r['wall_s']:.1f} | {r['status']} |")
    lines += ["", f"The fastest law ({best}), fitted again to its own closed-loop lap on {args.track} and fixed, "
              "on other circuits against each one's own C4 open-loop gain (C4 warm from C1, the law warm from "
              "C4):", "",
              "| track | C1 (s) | C4 open loop (s) | fixed law (s) | open-loop gain (s) | kept by the law (s) | share "
              "| law iterations | law wall (s) | all converged |", "|---|---|---|---|---|---|---|---|---|---|"]
    for c in cross:
        lines.append(f"| {c['track']} | {c['c1']:.3f} | {c['c4']:.3f} | {c['law']:.3f} | {c['full']:.3f} | "
                     f"{c['kept']:.3f} | {100 * c['share']:.0f} % | {c['iterations']} | {c['wall_s']:.1f} | "
                     f"{'yes' if c['ok'] else 'no'} |")
    lines += ["", "Figures: " + ", ".join(f"docs/figures/{f}" for f in files + surfaces)
              + " (each law's rear-wing angle of attack over its inputs, with the lap's operating points)."]
    write_section(args.section, lines)


if __name__ == "__main__":
    main()
