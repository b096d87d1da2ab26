"""Selectable variants of aerokit against its default, on the same cases: fresh processes,
variants interleaved (so a slow phase of the shared machine hits all of them), medians."""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
from pathlib import Path

from _md import write_section
from ipopt_options import run_variant

ROOT = Path(__file__).resolve().parents[1]
CASES = {"quickstart": ROOT / "configs" / "quickstart.toml", "c1": ROOT / "configs" / "paper" / "c1.toml",
         "c4": ROOT / "configs" / "paper" / "c4.toml"}
#: (column, key of run_variant's result, format)
COLUMNS = (("constraints", "n_g", "{:.0f}"), ("iterations", "iterations", "{:.0f}"), ("IPOPT (s)", "ipopt_s", "{:.1f}"),
           ("per iteration (s)", "per_it", "{:.3f}"), ("wall (s)", "wall_s", "{:.1f}"),
           ("user CPU (s)", "user_s", "{:.1f}"), ("system CPU (s)", "sys_s", "{:.2f}"),
           ("peak RSS (MB)", "peak_mb", "{:.0f}"))


def compare(section: str, heading: str, command: str, variants: dict[str, tuple[str, str]], cases: list[str],
            runs: int) -> None:
    """Solve every case with every variant (name: (TOML table, body); "default" first) ``runs`` times
    and write the section ``section`` of BENCHMARKS.md."""
    os.environ.setdefault("AEROKIT_TRACK_PATH", str(ROOT.parent / "shared" / "tracks"))
    rows = {(c, v): [] for c in cases for v in variants}
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(runs):
            for c in cases:
                for v, (table, body) in variants.items():
                    res = run_variant(CASES[c], body, Path(tmp), f"{c}-{v}-{i}", table=table)
                    rows[(c, v)].append(res)
                    print(c, v, i, res, flush=True)
    lines = [f"## {heading}", "",
             f"Written by `{command} --runs {runs}`: aerokit's default against each selectable variant (the "
             "script's docstring says what each changes), each a fresh `aerokit run`, the variants interleaved; "
             "medians.", "",
             "| case | variant | TOML | " + " | ".join(c[0] for c in COLUMNS) + " | vs default | lap time (s) | "
             "converged |", "|---" * (len(COLUMNS) + 6) + "|"]
    for c in cases:
        med = {}
        for v in variants:
            ok = [r for r in rows[(c, v)] if r and r["ok"]]
            if ok:
                med[v] = {k: statistics.median(r[k] for r in ok) for k in [col[1] for col in COLUMNS] + ["lap"]}
        for v, (table, body) in variants.items():
            toml = f"`[{table}] {body}`" if body else "-"
            n_ok = sum(bool(r and r["ok"]) for r in rows[(c, v)])
            if v not in med:
                lines.append(f"| {c} | {v} | {toml} |" + " |" * len(COLUMNS) + f" failed | | 0/{runs} |")
                continue
            m = med[v]
            ratio = f"{m['wall_s'] / med['default']['wall_s']:.2f}x" if "default" in med else ""
            cells = " | ".join(fmt.format(m[key]) for _, key, fmt in COLUMNS)
            lines.append(f"| {c} | {v} | {toml} | {cells} | {ratio} | {m['lap']:.3f} | {n_ok}/{runs} |")
    write_section(section, lines)


def main(doc: str, section: str, heading: str, script: str, variants: dict[str, tuple[str, str]],
         cases: tuple[str, ...] = tuple(CASES), unset_env: tuple[str, ...] = ()) -> None:
    """Command line of a variant benchmark: ``--runs``, ``--cases`` and ``--variants``, then :func:`compare`.

    ``unset_env``: environment variables removed for the solves (e.g. to measure a library default)."""
    ap = argparse.ArgumentParser(description=doc, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--cases", default=",".join(cases))
    ap.add_argument("--variants", default=",".join(variants))
    args = ap.parse_args()
    for var in unset_env:
        os.environ.pop(var, None)
    chosen = {v: variants[v] for v in args.variants.split(",")}
    compare(section, heading, f"python benchmarks/{script}", chosen, args.cases.split(","), args.runs)
