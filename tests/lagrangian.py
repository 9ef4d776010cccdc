"""An independent route to the PUMA 560 dynamics, for the tests only.

Lee's Lagrangian formulation (Fu, Gonzalez & Lee, "Robotics", §3.2): homogeneous link
transforms T_0i(q) from DH rows, pseudo-inertia matrices J_i built from Bejczy's link data
(second moments about frame i's origin), and

    D_jk = Σ_i trace(U_ij J_i U_ik^T),   U_ij = ∂T_0i/∂q_j = T_0(j-1) Q T_(j-1)i,
    V = Σ_i m_i g · z_0(T_0i r̄_i),       G = ∂V/∂q,
    Γ_ijk = ½(∂D_ij/∂q_k + ∂D_ik/∂q_j − ∂D_jk/∂q_i).

The frames that reproduce Bejczy's closed forms are DH rows (d, a, α) = (0, 0, −90°),
(0, a2, 0), (d3, a3, +90°): the lateral offset d3 sits on joint 3. Every function accepts
complex joint angles, so derivatives come from the complex step (f'(x) = Im f(x + iε)/ε,
exact to rounding), not from the closed forms under test.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from puma_description.parameters import PlantParameters

STEP = 1e-30  # complex-step size: no subtractive cancellation, so any tiny value works
_Q = np.array([[0, -1, 0, 0], [1, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]], dtype=complex)


def _dh(theta: complex, d: float, a: float, alpha: float) -> NDArray[np.complex128]:
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    return np.array(
        [[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0, sa, ca, d],
         [0, 0, 0, 1]],
        dtype=complex,
    )


class LagrangianModel:
    """D(q), V(q), G(q) and Christoffel symbols from the link data (optionally a payload)."""

    def __init__(
        self, params: PlantParameters, payload_kg: float = 0.0,
        payload_position: ArrayLike = (0.0, 0.0, 0.0),
    ) -> None:
        link = params.links
        self.gravity = params.gravity
        self.rows = [(0.0, 0.0, -np.pi / 2), (0.0, link.a2, 0.0), (link.d3, link.a3, np.pi / 2)]
        self.pseudo = []
        self.first_moments = []
        for i in range(3):
            m = link.mass[i]
            kxx, kyy, kzz = link.gyration_sq[i]
            r = np.array([*link.com[i], 1.0])
            J = np.diag([m * (-kxx + kyy + kzz) / 2, m * (kxx - kyy + kzz) / 2,
                         m * (kxx + kyy - kzz) / 2, 0.0])
            J[:3, 3] = J[3, :3] = m * r[:3]
            J[3, 3] = m
            moment = m * r
            if i == 2 and payload_kg:
                rp = np.array([*np.asarray(payload_position, dtype=float), 1.0])
                J = J + payload_kg * np.outer(rp, rp)
                moment = moment + payload_kg * rp
            self.pseudo.append(J)
            self.first_moments.append(moment)

    def _transforms(self, q: ArrayLike) -> list[NDArray[np.complex128]]:
        """A_1, A_2, A_3 for (possibly complex) joint angles."""
        return [_dh(qi, *row) for qi, row in zip(np.asarray(q), self.rows, strict=True)]

    def inertia(self, q: ArrayLike) -> NDArray[np.complex128]:
        a = self._transforms(q)
        prefix = [np.eye(4, dtype=complex)]  # T_0i for i = 0..3
        for ai in a:
            prefix.append(prefix[-1] @ ai)
        d = np.zeros((3, 3), dtype=complex)
        for i in range(1, 4):
            u = [prefix[j - 1] @ _Q @ np.linalg.solve(prefix[j - 1], prefix[i])
                 for j in range(1, i + 1)]
            for j in range(i):
                for k in range(i):
                    d[j, k] += np.trace(u[j] @ self.pseudo[i - 1] @ u[k].T)
        return d

    def potential(self, q: ArrayLike) -> complex:
        """V(q) = Σ m_i g z_i (J), z up along joint 1's axis."""
        total = 0.0 + 0.0j
        transform = np.eye(4, dtype=complex)
        for ai, moment in zip(self._transforms(q), self.first_moments, strict=True):
            transform = transform @ ai
            total += self.gravity * (transform @ moment)[2]
        return total

    def gravity_torque(self, q: ArrayLike) -> NDArray[np.float64]:
        """G = ∂V/∂q by the complex step."""
        base = np.asarray(q, dtype=complex)
        return np.array([self.potential(base + 1j * STEP * e).imag / STEP for e in np.eye(3)])

    def inertia_derivatives(self, q: ArrayLike) -> NDArray[np.float64]:
        """∂D/∂q_k, shape (3 k, 3, 3), by the complex step."""
        base = np.asarray(q, dtype=complex)
        return np.array([self.inertia(base + 1j * STEP * e).imag / STEP for e in np.eye(3)])

    def christoffel(self, q: ArrayLike) -> NDArray[np.float64]:
        """Γ_ijk of the first kind, shape (3, 3, 3)."""
        dd = self.inertia_derivatives(q)  # dd[k, i, j] = ∂D_ij/∂q_k
        gamma = np.empty((3, 3, 3))
        for i in range(3):
            for j in range(3):
                for k in range(3):
                    gamma[i, j, k] = 0.5 * (dd[k, i, j] + dd[j, i, k] - dd[i, j, k])
        return gamma

    def coriolis(self, q: ArrayLike, qd: ArrayLike) -> NDArray[np.float64]:
        w = np.asarray(qd, dtype=float)
        result: NDArray[np.float64] = np.einsum("ijk,j,k->i", self.christoffel(q), w, w)
        return result
