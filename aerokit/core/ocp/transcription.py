"""Direct orthogonal collocation coefficients (paper Section 5.2).

Within each interval the states are a Lagrange polynomial through the interval start and the
``degree`` collocation points (roots of the Legendre, or Radau, polynomial on [0, 1]). Three
matrices follow: C (derivatives at the collocation points), D (value at the interval end, for
continuity) and B (quadrature weights, for the objective integral of Eq. 43).
"""

from __future__ import annotations

import attrs
import casadi as ca
import numpy as np


@attrs.frozen(kw_only=True, eq=False)
class Collocation:
    degree: int
    scheme: str
    tau: np.ndarray  # collocation points in (0, 1], length degree
    C: np.ndarray  # (degree+1, degree): C[r, j] = dL_r/dtau at tau_j
    D: np.ndarray  # (degree+1,): L_r(1)
    B: np.ndarray  # (degree,): integral of L_j over [0, 1] for j = 1..degree
    A: np.ndarray  # (degree, degree): integral over [0, tau_j] of the Lagrange basis l_r through tau only

    @classmethod
    def create(cls, degree: int = 3, scheme: str = "legendre") -> "Collocation":
        if scheme not in ("legendre", "radau"):
            raise ValueError(f"collocation scheme must be 'legendre' or 'radau' (got {scheme!r})")
        if not 1 <= degree <= 9:
            raise ValueError(f"collocation degree must be between 1 and 9 (got {degree})")
        tau = np.array(ca.collocation_points(degree, scheme))
        nodes = np.concatenate([[0.0], tau])
        C = np.zeros((degree + 1, degree))
        D = np.zeros(degree + 1)
        B = np.zeros(degree + 1)
        for r in range(degree + 1):
            coeffs = np.array([1.0])
            for j in range(degree + 1):
                if j != r:
                    coeffs = np.convolve(coeffs, [1.0, -nodes[j]]) / (nodes[r] - nodes[j])
            poly = np.poly1d(coeffs)
            D[r] = poly(1.0)
            dpoly = np.polyder(poly)
            C[r, :] = dpoly(tau)
            B[r] = np.polyint(poly)(1.0)
        # integration matrix over the collocation points alone (for times inside an interval)
        A = np.zeros((degree, degree))
        for r in range(degree):
            coeffs = np.array([1.0])
            for j in range(degree):
                if j != r:
                    coeffs = np.convolve(coeffs, [1.0, -tau[j]]) / (tau[r] - tau[j])
            integ = np.polyint(np.poly1d(coeffs))
            A[:, r] = integ(tau) - integ(0.0)
        return cls(degree=degree, scheme=scheme, tau=tau, C=C, D=D, B=B[1:], A=A)


class DirectCollocation:
    """Direct orthogonal collocation of the state equations on a mesh; it owns its rows.

    Per interval k and collocation point j, with x' = dx/ds from the model at that point,

        h_k x'(Xc_j) - sum_r C[r, j] X_r = 0        (collocation: d * nx rows per interval)
        X_k+1 - sum_r D[r] X_r = 0                  (continuity, periodic: nx rows per interval)

    where X_0 = X_k (the mesh state) and X_r = Xc_r. A state that is not periodic (a component
    state closed ``"free"``) has no continuity row at the lap's end: the last interval's row is
    its end value alone, - sum_r D[r] X_r, which the assembler bounds (:meth:`end_rows`).
    The first is part nonlinear (the model's
    derivative, evaluated by the assembler's point block, enters with :meth:`dynamics_coefficients`),
    part linear; the second is linear. All rows are on the scaled variables, the derivative
    divided by the state's scale. Lap time is the quadrature sum of S_f (:meth:`quadrature_weights`).
    """

    rows = ("collocation", "continuity")

    def __init__(self, collocation: Collocation, mesh, layout, periodic: np.ndarray | None = None):
        self.collocation = collocation
        self.mesh = mesh
        self.layout = layout
        self._periodic = None if periodic is None else np.asarray(periodic, bool)

    @property
    def periodic(self) -> np.ndarray:
        """(nx,) which states close periodically (the rest: free at the end); default all."""
        return np.ones(self.layout.nx, bool) if self._periodic is None else self._periodic

    def end_rows(self, first: dict[str, int]) -> dict[int, int]:
        """{state index: row} of the end-value rows of the states that are not periodic."""
        lay = self.layout
        base = first["continuity"] + (lay.N - 1) * lay.nx
        return {int(i): base + int(i) for i in np.nonzero(~self.periodic)[0]}

    def row_counts(self) -> dict[str, int]:
        lay = self.layout
        return {"collocation": lay.d * lay.N * lay.nx, "continuity": lay.N * lay.nx}

    def collocation_rows(self, first: int, j: np.ndarray, k: np.ndarray) -> np.ndarray:
        """(n, nx): the collocation rows of the point instances (j, k), numbered from ``first``."""
        lay = self.layout
        return first + (j * lay.N + k)[:, None] * lay.nx + np.arange(lay.nx)[None, :]

    def dynamics_coefficients(self, k: np.ndarray, x_scale: np.ndarray) -> np.ndarray:
        """(n, nx): the factor h_k / scale on the model's derivative in the collocation rows of interval k."""
        return self.mesh.h[k][:, None] / x_scale[None, :]

    def quadrature_weights(self) -> np.ndarray:
        """(d, N): h_k B_j, the lap time being the sum of these times S_f at the collocation points."""
        return self.collocation.B[:, None] * self.mesh.h[None, :]

    def linear_rows(self, first: dict[str, int]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Triplets (rows, columns, values) of the linear part of both row blocks."""
        lay, col = self.layout, self.collocation
        N, d, nx = lay.N, lay.d, lay.nx
        rows, cols, vals = [], [], []
        ii = np.arange(nx)
        for j in range(d):
            for kidx in range(N):
                base = first["collocation"] + (j * N + kidx) * nx + ii
                rows.append(base); cols.append(lay.x(kidx, ii)); vals.append(np.full(nx, -col.C[0, j]))
                for r in range(d):
                    rows.append(base); cols.append(lay.xc(r, kidx, ii)); vals.append(np.full(nx, -col.C[r + 1, j]))
        for kidx in range(N):
            base = first["continuity"] + kidx * nx + ii
            wrap = ii if kidx < N - 1 else ii[self.periodic]  # a free state does not wrap to its start
            rows.append(base[wrap]); cols.append(lay.x((kidx + 1) % N, wrap)); vals.append(np.ones(wrap.size))
            rows.append(base); cols.append(lay.x(kidx, ii)); vals.append(np.full(nx, -col.D[0]))
            for r in range(d):
                rows.append(base); cols.append(lay.xc(r, kidx, ii)); vals.append(np.full(nx, -col.D[r + 1]))
        return np.concatenate(rows), np.concatenate(cols), np.concatenate(vals)
