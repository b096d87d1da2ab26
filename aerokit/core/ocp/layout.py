"""Where the variables of the optimal control problem live.

:class:`VariableLayout` names the model's variables: states x, controls u, algebraics z and
design parameters p, each group an ordered tuple of specs. The model reads its symbols, the
initial guess and the warm start fill their arrays, by name through it; only this class knows
the order. The state list is whatever the model declares (the chassis's nine states today).

:class:`Layout` places them in the NLP decision vector of a transcription with N intervals and
d collocation points: interval k holds [X_k (nx), Xc_{1..d} (d*nx), Z_{1..d} (d*nz), U_k (nu)];
the parameters follow.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import attrs
import numpy as np

from ..contract.variables import ParamSpec, VarSpec

#: the groups of variables, by the letter the paper and the NLP use
GROUPS = ("x", "u", "z", "p")


@attrs.frozen(kw_only=True, eq=False)
class VariableLayout:
    """The model's variables by group ("x", "u", "z", "p") and name."""

    states: tuple[VarSpec, ...]
    controls: tuple[VarSpec, ...]
    algebraics: tuple[VarSpec, ...]
    parameters: tuple[ParamSpec, ...]
    _index: dict = attrs.field(init=False, repr=False)

    def __attrs_post_init__(self):
        names = [s.name for g in GROUPS for s in self.specs(g)]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ValueError(f"duplicate variable names in the model: {dup}")
        object.__setattr__(self, "_index", {g: {s.name: i for i, s in enumerate(self.specs(g))} for g in GROUPS})

    def specs(self, group: str) -> tuple:
        return {"x": self.states, "u": self.controls, "z": self.algebraics, "p": self.parameters}[group]

    def size(self, group: str) -> int:
        return len(self.specs(group))

    def names(self, group: str) -> tuple[str, ...]:
        return tuple(s.name for s in self.specs(group))

    def index(self, group: str, name: str) -> int:
        """Position of variable ``name`` in its group's vector; KeyError names the group's variables."""
        try:
            return self._index[group][name]
        except KeyError:
            raise KeyError(f"no variable {name!r} among the {group}: {', '.join(self.names(group))}") from None

    def indices(self, group: str, names: Sequence[str]) -> list[int]:
        return [self.index(group, n) for n in names]

    def split(self, group: str, vector: Any) -> dict[str, Any]:
        """The elements (rows, for a 2-D array) of a group's vector by name."""
        return {s.name: vector[i] for i, s in enumerate(self.specs(group))}

    def values(self, group: str, attribute: str) -> np.ndarray:
        """One attribute of every spec of a group (``scale``, ``lower``, ``initial`` ...) as an array."""
        return np.array([getattr(s, attribute) for s in self.specs(group)], float)

    def fill(self, group: str, values: Mapping[str, Any], default: np.ndarray) -> np.ndarray:
        """A copy of ``default`` (one row per variable of the group) with the named rows replaced."""
        out = np.array(default, float, copy=True)
        for name, val in values.items():
            out[self.index(group, name)] = val
        return out


@attrs.frozen(kw_only=True, eq=False)
class Layout:
    """Where each variable sits in the NLP decision vector (numpy helpers for packing and unpacking)."""

    N: int
    d: int
    variables: VariableLayout

    nx = property(lambda self: self.variables.size("x"), doc="states per point")
    nu = property(lambda self: self.variables.size("u"), doc="controls per mesh point")
    nz = property(lambda self: self.variables.size("z"), doc="algebraics per collocation point")
    n_params = property(lambda self: self.variables.size("p"), doc="design parameters")

    @property
    def block(self) -> int:
        return self.nx * (1 + self.d) + self.nz * self.d + self.nu

    @property
    def size(self) -> int:
        return self.N * self.block + self.n_params

    def x(self, k, i):
        return k * self.block + i

    def xc(self, j, k, i):
        return k * self.block + self.nx * (1 + j) + i

    def z(self, j, k, i):
        return k * self.block + self.nx * (1 + self.d) + self.nz * j + i

    def u(self, k, i):
        return k * self.block + self.nx * (1 + self.d) + self.nz * self.d + i

    def p(self, i):
        return self.N * self.block + i

    def block_values(self, attribute: str) -> np.ndarray:
        """One spec attribute for every variable of an interval block, in block order."""
        v, d = self.variables, self.d
        xs = v.values("x", attribute)
        return np.concatenate([xs, np.tile(xs, d), np.tile(v.values("z", attribute), d), v.values("u", attribute)])

    def unpack(self, w: np.ndarray) -> dict[str, np.ndarray]:
        """Split a (physical) decision vector into x (nx,N), xc (d,nx,N), z (d,nz,N), u (nu,N), p."""
        w = np.asarray(w, float).reshape(-1)
        blk = w[: self.N * self.block].reshape(self.N, self.block).T
        a, b, c = self.nx, self.nx * (1 + self.d), self.nx * (1 + self.d) + self.nz * self.d
        return {"x": blk[:a], "xc": blk[a:b].reshape(self.d, self.nx, self.N),
                "z": blk[b:c].reshape(self.d, self.nz, self.N), "u": blk[c: c + self.nu],
                "p": w[self.N * self.block:]}

    def pack(self, x: np.ndarray, xc: np.ndarray, z: np.ndarray, u: np.ndarray, p: np.ndarray) -> np.ndarray:
        blk = np.concatenate([x, xc.reshape(self.d * self.nx, self.N), z.reshape(self.d * self.nz, self.N), u])
        return np.concatenate([blk.T.reshape(-1), np.asarray(p, float).reshape(-1)])
