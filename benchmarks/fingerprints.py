"""Fingerprints of the transcribed NLP (no solve): the hash of every stage function's expression
graph, index arrays, data, linear rows, regulariser and scaling (StructuredNLP.fingerprint).

    python benchmarks/fingerprints.py [--out FILE] [--compare benchmarks/data/fingerprints.json]

A refactoring that must leave the problem unchanged (the planar model term for term, the 3-D
model, the component states) compares the fingerprints before and after it: the same hash means
the same NLP, so the same laps and iteration counts. Configs whose track is not on the search
path are skipped and named. benchmarks/data/fingerprints.json holds those of 0.2.0's problems
(unchanged since the commit before the point-data and summaries refactoring).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = {
    "quickstart": ("configs/quickstart.toml", {}),
    "quickstart-20m": ("configs/quickstart.toml", {"grid.step": 20.0}),
    "c1": ("configs/paper/c1.toml", {}),
    "c4": ("configs/paper/c4.toml", {}),
    "c1-constant": ("configs/paper/c1-constant.toml", {}),
    "c1-energy": ("configs/paper/c1-energy.toml", {}),
    "c4-energy": ("configs/paper/c4-energy.toml", {}),
    "c1-catalunya-3d": ("configs/tracks3d/c1-catalunya-3d.toml", {}),
    "c1-mugello-3d": ("configs/tracks3d/c1-mugello-3d.toml", {}),
}
#: configs solved on a fixed non-uniform mesh: every other interval of the uniform 20 m one split in two
NONUNIFORM = {"quickstart-nonuniform": "quickstart", "c1-energy-nonuniform": "c1-energy",
              "c1-catalunya-3d-nonuniform": "c1-catalunya-3d"}


def fingerprints() -> dict[str, str]:
    from aerokit.core.config.load import load_config
    from aerokit.core.contract.errors import AerokitError
    from aerokit.core.host.plugins import make_plugin_manager
    from aerokit.core.ocp.build import build_problem
    from aerokit.core.ocp.mesh import Mesh

    plugins = make_plugin_manager()
    out = {}
    for name, (path, values) in CONFIGS.items():
        try:
            cfg = load_config(ROOT / path, plugins.registry)
            if values:
                cfg = cfg.with_values(values)
            prob = build_problem(cfg, plugins)
        except AerokitError as exc:
            print(f"{name}: skipped ({str(exc).splitlines()[0][:120]})", file=sys.stderr)
            continue
        out[name] = prob.structured.fingerprint()
        print(f"{name}: {out[name]}  (n_w {prob.n_w}, n_g {prob.n_g})")
    for name, base in NONUNIFORM.items():
        path, values = CONFIGS[base]
        try:
            cfg = load_config(ROOT / path, plugins.registry).with_values({**values, "grid.step": 20.0})
            track = build_problem(cfg, plugins).track
        except AerokitError:
            print(f"{name}: skipped", file=sys.stderr)
            continue
        n = int(round(track.length / 20.0))
        s = np.arange(n + 1) * track.length / n
        pts = np.sort(np.concatenate([s, 0.5 * (s[:-1] + s[1:])[::2]]))
        prob = build_problem(cfg, plugins, mesh=Mesh.from_points(pts))
        out[name] = prob.structured.fingerprint()
        print(f"{name}: {out[name]}  (n_w {prob.n_w}, n_g {prob.n_g})")
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, help="write the fingerprints to this JSON file")
    ap.add_argument("--compare", type=Path, help="compare with the fingerprints in this JSON file")
    args = ap.parse_args()
    if args.compare and not args.compare.is_file():
        ap.error(f"--compare {args.compare}: no such file (write one with --out)")
    got = fingerprints()
    if args.out:
        args.out.write_text(json.dumps(got, indent=1) + "\n")
    if args.compare:
        want = json.loads(args.compare.read_text())
        bad = [k for k in want if k in got and got[k] != want[k]]
        for k in want:
            print(f"{k}: {'same' if got.get(k) == want[k] else ('not built' if k not in got else 'DIFFERENT')}")
        return 1 if bad else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
