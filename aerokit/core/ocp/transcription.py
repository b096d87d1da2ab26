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
