"""Known answers for a rectangular tank on a flexible support: the design codes' impulsive +
convective (two-mass) model, and the same linear system integrated exactly.

Tank: length L along the motion, fill H, width W, density ρ; m = ρ L H W. Potential flow gives the
convective (sloshing) modes j = 1, 3, 5, … (EN 1998-4:2006 Annex A.4, rectangular tanks, after
Graham & Rodriguez 1952; the same series as slosh's linear model):

    ω_j² = g (jπ/L) tanh(jπ H/L),   m_j = m · 8 tanh(jπ H/L) / ((jπ)³ H/L),

and the impulsive mass is what moves with the walls, m_i = m − Σ m_j. The codes keep the first
convective mode (EN 1998-4 A.4; ACI 350.3-06 §9.2) and put the rest into m_i. Housner's closed
forms (1963; TID-7024 ch. 6) approximate the same for half-length l = L/2:

    m_i/m = tanh(√3 l/H)/(√3 l/H),  m_1/m = 0.527 (l/H) tanh(1.58 H/l),  ω_1² = (1.58 g/l) tanh(1.58 H/l).

On a support of mass m_s and stiffness k (damping c = 2ζ√(k m_s), as slosh_support), with u the
support's displacement relative to the ground and w_j each convective mass's relative to the tank,

    (m_s + m_i + Σm_j) ü + Σ m_j ẅ_j + c u̇ + k u = −(m_s + m_i + Σm_j) a_g,
    m_j ü + m_j ẅ_j + c_j ẇ_j + k_j w_j = −m_j a_g,      k_j = m_j ω_j², c_j = 2ζ_j m_j ω_j,

and the liquid's force on the tank is F = −m_i a_tank − Σ m_j (a_tank + ẅ_j), a_tank = a_g + ü.
"""

import math

import numpy as np

G = 9.80665


def convective(length, fill, width=1.0, density=1000.0, gravity=G, modes=1):
    """[(m_j [kg], ω_j [rad/s])] for j = 1, 3, 5, … (EN 1998-4 A.4), and the liquid mass m [kg]."""
    m = density * length * fill * width
    result = []
    for i in range(modes):
        j = 2 * i + 1
        x = j * math.pi * fill / length
        result.append((m * 8.0 * math.tanh(x) / ((j * math.pi) ** 3 * fill / length),
                       math.sqrt(gravity * j * math.pi / length * math.tanh(x))))
    return result, m


def housner(length, fill, width=1.0, density=1000.0, gravity=G):
    """Housner's (1963) m_i [kg], m_1 [kg], ω_1 [rad/s]."""
    m = density * length * fill * width
    l = 0.5 * length
    a = math.sqrt(3.0) * l / fill
    return (m * math.tanh(a) / a, m * 0.527 * (l / fill) * math.tanh(1.58 * fill / l),
            math.sqrt(1.58 * gravity / l * math.tanh(1.58 * fill / l)))


class Coupled:
    """The support + impulsive mass + convective oscillators, as one linear system."""

    def __init__(self, support_mass, stiffness, damping_ratio, impulsive, convective_modes, sloshing_damping=0.0):
        self.mi, self.modes = impulsive, list(convective_modes)
        n = 1 + len(self.modes)
        total = support_mass + impulsive + sum(mj for mj, _ in self.modes)
        M, K, C = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
        M[0, 0], K[0, 0], C[0, 0] = total, stiffness, 2.0 * damping_ratio * math.sqrt(stiffness * support_mass)
        r = np.zeros(n)
        r[0] = total
        for j, (mj, wj) in enumerate(self.modes, start=1):
            M[0, j] = M[j, 0] = M[j, j] = mj
            K[j, j], C[j, j] = mj * wj * wj, 2.0 * sloshing_damping * mj * wj
            r[j] = mj
        self.M, self.K, self.C, self.r = M, K, C, r
        Minv = np.linalg.inv(M)
        self.A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])
        self.b = np.concatenate([np.zeros(n), -Minv @ r])

    def periods(self):
        """Undamped natural periods [s], longest first."""
        w2 = np.linalg.eigvals(np.linalg.solve(self.M, self.K)).real
        return sorted(2.0 * math.pi / np.sqrt(w2), reverse=True)

    def history(self, times, a_g):
        """The exact response to a_g linear between the samples (times[k], a_g[k]) (uniform times):
        columns u [m], a_tank [m/s²], F (the liquid's force on the tank) [N], base shear k u + c u̇ [N]."""
        h = times[1] - times[0]
        lam, V = np.linalg.eig(self.A * h)
        Vi = np.linalg.inv(V)
        Phi = (V @ np.diag(np.exp(lam)) @ Vi).real
        Ainv = np.linalg.inv(self.A)
        I = np.eye(len(self.b))
        G0 = Ainv @ (Phi - I) @ self.b
        G1 = Ainv @ (G0 - h * self.b) / h
        n = len(self.r)
        z = np.zeros(2 * n)
        rows = []
        for k in range(len(times)):
            if k > 0:
                z = Phi @ z + G0 * a_g[k - 1] + G1 * (a_g[k] - a_g[k - 1])
            acc = self.A[n:] @ z + self.b[n:] * a_g[k]
            a_tank = a_g[k] + acc[0]
            force = -self.mi * a_tank - sum(mj * (a_tank + acc[j]) for j, (mj, _) in enumerate(self.modes, start=1))
            rows.append([z[0], a_tank, force, self.K[0, 0] * z[0] + self.C[0, 0] * z[n]])
        return np.array(rows)


def prony_periods(signal, h, count, skip=0):
    """The periods [s] of the `count` damped sinusoids that make up a sampled free vibration
    (linear prediction of order 2·count by least squares, then the roots), longest first."""
    y = np.asarray(signal[skip:], dtype=float)
    p = 2 * count
    rows = np.array([y[i:i + p][::-1] for i in range(len(y) - p)])
    coefficients, *_ = np.linalg.lstsq(rows, y[p:], rcond=None)
    roots = np.roots(np.concatenate([[1.0], -coefficients]))
    omegas = sorted({round(abs(np.angle(z)) / h, 9) for z in roots if np.angle(z) > 1e-9})
    return sorted((2.0 * math.pi / w for w in omegas), reverse=True)
