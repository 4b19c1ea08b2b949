"""The paper's laws (21)-(26) and Delta_k (4), sampled, written out in plain numpy for the tests.

This is a second implementation of the controller, kept deliberately independent of the
package: it imports nothing from ``ailc``, evaluates its own Gaussian basis and its own
command filter, and follows the sampled-data order documented in ``ailc/control/ailc_kernel.py``
(the reference semantics) and docs/DESIGN.md:

at each sample, with the estimates as the previous sample left them,
  z1 = x1 - yr;  alpha1 (21);  alpha1_dot;  z2 = x2 - alpha1;  alpha2 (22);  alpha2_dot;
  z3 = x3 - alpha2;  u (23);
then one forward-Euler step of the adaptive laws (24)-(26) with this sample's xi_i, z_i,
yr_dot, alpha2_dot, followed by the optional box projections of P_hat and S_hat.

alpha_i_dot: the command filter tau alpha_f_dot = alpha - alpha_f, discretised exactly
(alpha_f += (1 - exp(-dt/tau)) (alpha - alpha_f)); the estimate (alpha - alpha_f)/tau is taken
before the filter moves. At the first sample of a trial alpha_f = alpha and the estimate is 0.
The backward difference (alpha - alpha_prev)/dt is the alternative (also 0 at the first sample).
"""

from __future__ import annotations

import math

import numpy as np

#: which states feed each network: xi1(x1), xi2(x1, x2), xi3(x2, x3) (EQUATIONS item 6)
NETWORK_STATES = ((0,), (0, 1), (1, 2))
STATE_NAMES = ("gamma", "alpha", "q")


def basis(z, centres, widths):
    """xi_j(z) = exp(-sum_m (z_m - C[j, m])^2 / (2 b_m^2)), node by node."""
    z = np.asarray(z, dtype=float)
    d = (z[None, :] - centres) / np.asarray(widths, dtype=float)[None, :]
    return np.exp(-0.5 * np.sum(d * d, axis=1))


class HandAILC:
    """The controller of the paper as a plain-Python object (no numba, no shared code).

    Parameters (units as in the paper): c = (c1, c2, c3); G1, G4, G6 the diagonals of
    Gamma_1, Gamma_4, Gamma_6; G2, G3, G5, G7, G8 scalars; ``ranges``/``widths`` per input
    name ("gamma", "alpha", "q", and "time" when ``time_input``); w0 = (w1, w2, w3);
    S0 = (S1, S2, S3); P0 = (P1, P2); Delta_k = max(a / k^l, floor); p_sign +1 (as printed)
    or -1 (Lyapunov); derivative "filter" (tau) or "difference".
    """

    def __init__(
        self,
        *,
        c,
        G1,
        G2,
        G3,
        G4,
        G5,
        G6,
        G7,
        G8,
        nodes,
        ranges,
        widths,
        w0,
        S0,
        P0,
        delta_a,
        delta_l,
        delta_floor,
        p_sign,
        derivative,
        tau,
        dt,
        time_input=False,
        P1_bounds=None,
        P2_bounds=None,
        S_max=None,
    ):
        self.c = [float(v) for v in c]
        self.G_w = [np.asarray(G1, float), np.asarray(G4, float), np.asarray(G6, float)]
        self.G_S = [float(G2), float(G5), float(G7)]
        self.G_P = [float(G3), float(G8)]
        self.w = [np.array(v, dtype=float) for v in w0]
        self.S = [float(v) for v in S0]
        self.P = [float(v) for v in P0]
        self.delta_a, self.delta_l, self.delta_floor = delta_a, delta_l, delta_floor
        self.p_sign, self.derivative, self.tau, self.dt = float(p_sign), derivative, tau, dt
        self.time_input = time_input
        self.P_bounds = [P1_bounds or (-math.inf, math.inf), P2_bounds or (-math.inf, math.inf)]
        self.S_max = list(S_max) if S_max is not None else [math.inf] * 3
        self.centres, self.widths = [], []
        for states in NETWORK_STATES:
            names = [STATE_NAMES[i] for i in states] + (["time"] if time_input else [])
            self.centres.append(np.column_stack([np.linspace(*ranges[m], nodes) for m in names]))
            self.widths.append([widths[m] for m in names])
        self.inv_delta = None
        self.first = True
        self.memory = [0.0, 0.0]  # filter states alpha_f (or previous alpha), for alpha1, alpha2

    def begin_trial(self, k):
        self.inv_delta = 1.0 / max(self.delta_a / k**self.delta_l, self.delta_floor)
        self.first = True

    def estimates(self):
        """Flat [w1, w2, w3, S1, S2, S3, P1, P2], the layout of AILC.estimates()."""
        return np.concatenate(self.w + [np.array(self.S), np.array(self.P)])

    def _alpha_dot(self, i, alpha):
        if self.first:
            self.memory[i] = alpha
            return 0.0
        if self.derivative == "filter":
            rate = (alpha - self.memory[i]) / self.tau  # before the filter moves
            self.memory[i] += (1.0 - math.exp(-self.dt / self.tau)) * (alpha - self.memory[i])
            return rate
        rate = (alpha - self.memory[i]) / self.dt
        self.memory[i] = alpha
        return rate

    def xi(self, x, t):
        """The three bases (xi1, xi2, xi3) at state x and time t."""
        out = []
        for net, states in enumerate(NETWORK_STATES):
            z = [x[i] for i in states] + ([t] if self.time_input else [])
            out.append(basis(z, self.centres[net], self.widths[net]))
        return out

    def step(self, x, t, yr, yr_dot):
        """One sample; returns a dict of every intermediate value and of each term of (21)-(23)."""
        (c1, c2, c3), inv_d = self.c, self.inv_delta
        (w1, w2, w3), (S1, S2, S3), (P1, P2) = self.w, self.S, self.P
        xi1, xi2, xi3 = self.xi(x, t)
        z1 = x[0] - yr  # eq. 6
        terms21 = (-w1 @ xi1, -inv_d * z1 * S1, -c1 * z1, P1 * yr_dot)
        alpha1 = sum(terms21)  # eq. 21
        alpha1_dot = self._alpha_dot(0, alpha1)
        z2 = x[1] - alpha1  # eq. 7
        terms22 = (-w2 @ xi2, -inv_d * z2 * S2, -c2 * z2, alpha1_dot, -z1)
        alpha2 = sum(terms22)  # eq. 22
        alpha2_dot = self._alpha_dot(1, alpha2)
        z3 = x[2] - alpha2  # eq. 8
        terms23 = (-w3 @ xi3, -inv_d * z3 * S3, -c3 * z3, P2 * alpha2_dot, -z2)
        u = sum(terms23)  # eq. 23
        self.first = False

        # eq. 24-26, each law with its own gain and its own error signal
        rates = {
            "w1": self.G_w[0] * xi1 * z1,
            "w2": self.G_w[1] * xi2 * z2,
            "w3": self.G_w[2] * xi3 * z3,
            "S1": self.G_S[0] * z1**2 * inv_d,
            "S2": self.G_S[1] * z2**2 * inv_d,
            "S3": self.G_S[2] * z3**2 * inv_d,
            "P1": self.p_sign * self.G_P[0] * yr_dot * z1,
            "P2": self.p_sign * self.G_P[1] * alpha2_dot * z3,
        }
        self.w = [w + self.dt * rates[f"w{i + 1}"] for i, w in enumerate(self.w)]
        self.S = [min(S + self.dt * rates[f"S{i + 1}"], self.S_max[i]) for i, S in enumerate(self.S)]
        self.P = [
            min(max(P + self.dt * rates[f"P{i + 1}"], lo), hi)
            for i, (P, (lo, hi)) in enumerate(zip(self.P, self.P_bounds))
        ]
        return {
            "z1": z1,
            "z2": z2,
            "z3": z3,
            "alpha1": alpha1,
            "alpha2": alpha2,
            "alpha1_dot": alpha1_dot,
            "alpha2_dot": alpha2_dot,
            "u": u,
            "terms21": terms21,
            "terms22": terms22,
            "terms23": terms23,
            "rates": rates,
        }
