"""Relaxed stages of a cold start: the path constraints that declare a homotopy
(``Constraint.homotopy``), where their rows are, and their bounds in each stage.

The assembler records one :class:`Relaxation` per such constraint; the solve strategy
(:mod:`aerokit.core.solve.strategy`) solves stage 1, 2, ... with the relaxed bounds before the
real problem, each stage warm-starting the next.
"""

from __future__ import annotations

import attrs
import numpy as np


@attrs.frozen(kw_only=True, eq=False)
class Relaxation:
    """One path constraint's rows in g and its scaled (lower, upper) bounds, stage by stage."""

    name: str
    rows: np.ndarray
    stages: tuple[tuple[float, float], ...]


def relaxations(constraints, at: np.ndarray, mesh_cols: np.ndarray, p_rows: np.ndarray,
                m_rows: np.ndarray) -> tuple[Relaxation, ...]:
    """The relaxations of the path ``constraints`` that declare a homotopy. ``at`` (d, ng): where
    each is enforced among the collocation points, ``mesh_cols``: the constraints enforced on the
    mesh values; ``p_rows`` (d, N, ng) and ``m_rows`` (N, n_mesh) their rows."""
    out = []
    mesh_pos = {int(c): k for k, c in enumerate(mesh_cols)}
    for c, con in enumerate(constraints):
        if not con.homotopy:
            continue
        if c in mesh_pos:
            rows = m_rows[:, mesh_pos[c]]
        else:
            rows = np.concatenate([p_rows[j, :, c] for j in range(at.shape[0]) if at[j, c]])
        out.append(Relaxation(name=con.name, rows=np.asarray(rows, np.int64),
                              stages=tuple((float(lo) / con.scale, float(hi) / con.scale) for lo, hi in con.homotopy)))
    return tuple(out)


def stage_count(relaxed: tuple[Relaxation, ...]) -> int:
    """How many relaxed stages a cold start solves before the real problem."""
    return max((len(r.stages) for r in relaxed), default=0)


def apply_stage(relaxed: tuple[Relaxation, ...], k: int, lbg: np.ndarray, ubg: np.ndarray) -> None:
    """Set, in place, the bounds of stage ``k`` (0-based) on each relaxation that has one."""
    for r in relaxed:
        if k < len(r.stages):
            lbg[r.rows], ubg[r.rows] = r.stages[k]
