"""The sampled-data AILC controller: laws (21)-(23), adaptive laws (24)-(26), Delta_k (4).

The controller runs at the plant's sample period dt. At sample n, with measured state
x = (x1, x2, x3) and reference (yr, yr_dot), it computes z1, alpha1 (21), z2, alpha2 (22), z3
and u (23), then advances the estimates w_hat_i, S_hat_i, P_hat_i one step of forward Euler
along (24)-(26). The learned estimates are *not* reset between trials: trial k starts with
the values trial k-1 ended with (Assumption 5); only the derivative estimator's internal
state restarts with each trial.

alpha1_dot and alpha2_dot (which the paper does not say how to obtain) come from one of two
estimators, chosen by ``derivative``:

``"filter"`` (default)
    a first-order command filter of time constant ``tau`` (s): alpha_f tracks alpha through
    tau*alpha_f_dot = alpha - alpha_f, discretised exactly for the held sample, and
    alpha_dot is estimated as (alpha - alpha_f)/tau. It starts at alpha_f = alpha (estimate 0).
``"difference"``
    the backward difference (alpha[n] - alpha[n-1]) / dt (0 at the first sample).

Everything the kernel needs sits in one float array ``mem`` plus an int array ``lay`` of
offsets, so that one compiled call per sample is cheap also from a Python loop (JSBSim).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numba as nb
import numpy as np

from . import laws
from .rbf import diagonal_centres, rbf_layer

__all__ = ["ControllerConfig", "AILC", "controller_step", "TRACE_LABELS"]

#: columns of the per-sample trace the kernel writes (rad, rad/s, s)
TRACE_LABELS = ("t", "x1", "x2", "x3", "yr", "z1", "z2", "z3", "u", "alpha1", "alpha2", "alpha1_dot", "alpha2_dot")

# Scalar slots at the head of mem.
(S_C1, S_C2, S_C3, S_INV_DELTA, S_DT, S_TAU, S_P_SIGN, S_DERIV,
 S_P1_LO, S_P1_HI, S_P2_LO, S_P2_HI, S_A1_PREV, S_A2_PREV, S_FIRST, S_FILTER_GAIN,
 S_S1_HI, S_S2_HI, S_S3_HI, S_X1_MAX, S_X2_MAX, S_X3_MAX) = range(22)
N_SCALARS = 22
DERIV_FILTER, DERIV_DIFFERENCE = 0.0, 1.0

# Entries of lay: offsets into mem, then sizes.
# Per-network entries are consecutive (L_C1 + i is network i's centres, i = 0, 1, 2).
(L_EST, L_GAIN, L_C1, L_C2, L_C3, L_IW1, L_IW2, L_IW3, L_Z1, L_Z2, L_Z3, L_XI1, L_XI2, L_XI3,
 L_NODES, L_D1, L_D2, L_D3, L_TIME, L_NEST) = range(20)
N_LAY = 20


@dataclass
class ControllerConfig:
    """Controller settings (units: c_i 1/s; gains as in the paper; widths in the inputs' units).

    ``G1``, ``G4``, ``G6`` are the diagonals of Gamma_1, Gamma_4, Gamma_6 (length ``nodes``);
    the other G's are scalars. ``ranges``/``widths`` map each network input ("gamma", "alpha",
    "q", and "time" when ``time_input``) to its centre range (lo, hi) and RBF width b.
    """

    c1: float = 23.0
    c2: float = 3.0
    c3: float = 40.0
    G1: np.ndarray = field(default_factory=lambda: np.full(9, 0.1))
    G2: float = 70.0
    G3: float = 0.1
    G4: np.ndarray = field(default_factory=lambda: np.full(9, 0.1))
    G5: float = 1.0
    G6: np.ndarray = field(default_factory=lambda: np.full(9, 0.1))
    G7: float = 1000.0
    G8: float = 0.1
    nodes: int = 9
    ranges: dict = field(default_factory=lambda: {"gamma": (-1.0, 1.0), "alpha": (-1.0, 1.0), "q": (-1.0, 1.0)})
    widths: dict = field(default_factory=lambda: {"gamma": 5.3, "alpha": 5.3, "q": 5.3})
    time_input: bool = False
    w1_0: np.ndarray = field(default_factory=lambda: np.zeros(9))
    w2_0: np.ndarray = field(default_factory=lambda: np.zeros(9))
    w3_0: np.ndarray = field(default_factory=lambda: np.zeros(9))
    S_0: tuple = (0.1, 0.1, 0.1)
    P_0: tuple = (0.01, 0.01)
    delta_a: float = 1.0
    delta_l: int = 2
    delta_floor: float = 0.0
    p_sign: str = "lyapunov"          # or "as_printed"
    derivative: str = "filter"        # or "difference"
    tau: float = 0.01                 # s, command-filter time constant
    P1_bounds: tuple | None = None    # box projection of P1_hat (lo, hi), or None
    P2_bounds: tuple | None = None
    S_max: tuple | None = None        # upper bounds (S1, S2, S3) of the S_hat projection, or None

    NETWORK_INPUTS = (("gamma",), ("gamma", "alpha"), ("alpha", "q"))


class AILC:
    """The adaptive iterative learning controller, holding its learned estimates.

    Parameters
    ----------
    config : ControllerConfig
    dt : float
        Sample period, s.

    Use :meth:`begin_trial` before each trial k = 1, 2, ...; then :meth:`step` per sample (or
    the compiled :func:`controller_step` on :meth:`kernel`'s arrays, as ``ailc.trial`` does).
    """

    def __init__(self, config: ControllerConfig, dt: float):
        self.config = cfg = config
        self.dt = float(dt)
        n = cfg.nodes
        dims = [len(names) + (1 if cfg.time_input else 0) for names in cfg.NETWORK_INPUTS]
        n_est = 3 * n + 5
        sizes = {
            L_EST: n_est, L_GAIN: n_est,
            L_C1: n * dims[0], L_IW1: dims[0], L_C2: n * dims[1], L_IW2: dims[1], L_C3: n * dims[2], L_IW3: dims[2],
            L_XI1: n, L_XI2: n, L_XI3: n, L_Z1: dims[0], L_Z2: dims[1], L_Z3: dims[2],
        }
        lay = np.zeros(N_LAY, dtype=np.int64)
        off = N_SCALARS
        for key in sorted(sizes):
            lay[key] = off
            off += sizes[key]
        lay[L_NODES], lay[L_D1], lay[L_D2], lay[L_D3] = n, dims[0], dims[1], dims[2]
        lay[L_TIME], lay[L_NEST] = int(cfg.time_input), n_est
        self.lay = lay
        self.mem = mem = np.zeros(off)

        mem[S_C1], mem[S_C2], mem[S_C3] = cfg.c1, cfg.c2, cfg.c3
        mem[S_DT], mem[S_TAU] = self.dt, cfg.tau
        mem[S_FILTER_GAIN] = -np.expm1(-self.dt / cfg.tau)   # 1 - exp(-dt/tau), exact ZOH discretisation
        mem[S_P_SIGN] = laws.P_SIGN_LYAPUNOV if cfg.p_sign == "lyapunov" else laws.P_SIGN_AS_PRINTED
        mem[S_DERIV] = DERIV_FILTER if cfg.derivative == "filter" else DERIV_DIFFERENCE
        for lo_slot, bounds in ((S_P1_LO, cfg.P1_bounds), (S_P2_LO, cfg.P2_bounds)):
            lo, hi = bounds if bounds is not None else (-np.inf, np.inf)
            mem[lo_slot], mem[lo_slot + 1] = lo, hi
        mem[S_S1_HI:S_S3_HI + 1] = cfg.S_max if cfg.S_max is not None else np.inf
        mem[S_X1_MAX:S_X3_MAX + 1] = np.inf
        gain = self._view(L_GAIN, n_est)
        gain[:n], gain[n:2 * n], gain[2 * n:3 * n] = cfg.G1, cfg.G4, cfg.G6
        gain[3 * n:3 * n + 5] = cfg.G2, cfg.G5, cfg.G7, cfg.G3, cfg.G8
        for i in range(3):
            c_key, w_key = L_C1 + i, L_IW1 + i
            names = list(cfg.NETWORK_INPUTS[i]) + (["time"] if cfg.time_input else [])
            centres = diagonal_centres(n, [tuple(cfg.ranges[m]) for m in names])
            self._view(c_key, centres.size)[:] = centres.ravel()
            self._view(w_key, len(names))[:] = [1.0 / cfg.widths[m] for m in names]
        self.set_estimates(np.concatenate([cfg.w1_0, cfg.w2_0, cfg.w3_0, cfg.S_0, cfg.P_0]))
        self.k = 0

    def _view(self, key: int, size: int) -> np.ndarray:
        return self.mem[self.lay[key]:self.lay[key] + size]

    # --- learned estimates -------------------------------------------------------------
    @property
    def n_estimates(self) -> int:
        return int(self.lay[L_NEST])

    def estimates(self) -> np.ndarray:
        """Copy of the flat estimate vector [w1 (n), w2 (n), w3 (n), S1, S2, S3, P1, P2]."""
        return self._view(L_EST, self.n_estimates).copy()

    def set_estimates(self, values: np.ndarray) -> None:
        values = np.asarray(values, dtype=float)
        if values.shape != (self.n_estimates,):
            raise ValueError(f"estimate vector must have shape ({self.n_estimates},), got {values.shape}")
        self._view(L_EST, self.n_estimates)[:] = values

    def split(self, est: np.ndarray | None = None) -> dict:
        """Name the parts of an estimate vector: w1, w2, w3 (n,), S (3,), P (2,)."""
        e = self.estimates() if est is None else est
        n = self.config.nodes
        return {"w1": e[:n], "w2": e[n:2 * n], "w3": e[2 * n:3 * n], "S": e[3 * n:3 * n + 3], "P": e[3 * n + 3:3 * n + 5]}

    # --- trials -----------------------------------------------------------------------
    def delta(self, k: int) -> float:
        """Delta_k of eq. 4 for trial k (with the configured floor)."""
        c = self.config
        return float(laws.delta_k(k, c.delta_a, c.delta_l, c.delta_floor))

    def begin_trial(self, k: int) -> None:
        """Prepare trial k (1-based): set 1/Delta_k, restart the derivative estimator.

        The learned estimates are left as the previous trial ended them (Assumption 5).
        """
        if k < 1:
            raise ValueError(f"trial index k starts at 1, got {k}")
        self.k = k
        self.mem[S_INV_DELTA] = 1.0 / self.delta(k)
        self.mem[S_FIRST] = 1.0

    def set_state_bounds(self, max_abs_x) -> None:
        """Refuse to act (return u = NaN) on a measured state with |x_i| > max_abs_x[i] or NaN."""
        self.mem[S_X1_MAX:S_X3_MAX + 1] = max_abs_x

    def kernel(self):
        """(controller_step, mem, lay) for the compiled trial loop."""
        return controller_step, self.mem, self.lay

    def step(self, x, t: float, yr: float, yr_dot: float, trace_row: np.ndarray | None = None) -> float:
        """One sample: return u (rad) for measured x at time t (s) and update the estimates."""
        trace = np.zeros((1, len(TRACE_LABELS))) if trace_row is None else trace_row.reshape(1, -1)
        return controller_step(self.mem, self.lay, np.asarray(x, dtype=float), t, yr, yr_dot, trace, 0)


@nb.njit(cache=True, inline="always")
def _derivative(mem, slot, alpha):
    """alpha_dot estimate (filter or backward difference); updates the estimator's state."""
    dt = mem[S_DT]
    if mem[S_FIRST] != 0.0:
        mem[slot] = alpha
        return 0.0
    if mem[S_DERIV] == DERIV_FILTER:
        tau = mem[S_TAU]
        rate = (alpha - mem[slot]) / tau
        mem[slot] += mem[S_FILTER_GAIN] * (alpha - mem[slot])
        return rate
    rate = (alpha - mem[slot]) / dt
    mem[slot] = alpha
    return rate


@nb.njit(cache=True, inline="always")
def _clip(v, lo, hi):
    """Clip v to [lo, hi]; a NaN stays NaN (so divergence is still seen)."""
    if v < lo:
        return lo
    if v > hi:
        return hi
    return v


@nb.njit(cache=True, inline="always")
def _network(mem, lay, net, x, t):
    """Fill network ``net``'s input and basis in mem; return its output w_hat' xi."""
    nodes = lay[L_NODES]
    d = lay[L_D1 + net]
    z_off, c_off, iw_off, xi_off = lay[L_Z1 + net], lay[L_C1 + net], lay[L_IW1 + net], lay[L_XI1 + net]
    # xi1(x1), xi2(x1, x2), xi3(x2, x3), each optionally with time appended.
    first = 0 if net < 2 else 1
    mem[z_off] = x[first]
    if net > 0:
        mem[z_off + 1] = x[first + 1]
    if lay[L_TIME] != 0:
        mem[z_off + d - 1] = t
    rbf_layer(mem, z_off, d, c_off, iw_off, xi_off, nodes)
    w_off = lay[L_EST] + net * nodes
    out = 0.0
    for j in range(nodes):
        out += mem[w_off + j] * mem[xi_off + j]
    return out


@nb.njit(cache=True)
def controller_step(mem, lay, x, t, yr, yr_dot, trace, n):
    """One controller sample. Returns u (rad); writes trace row n (TRACE_LABELS).

    A measured state beyond the bounds of :meth:`AILC.set_state_bounds` (or NaN) is not
    acted on: the row records it and u = NaN is returned, estimates untouched.
    """
    if not (abs(x[0]) <= mem[S_X1_MAX] and abs(x[1]) <= mem[S_X2_MAX] and abs(x[2]) <= mem[S_X3_MAX]):
        trace[n, :] = np.nan
        trace[n, 0], trace[n, 1], trace[n, 2], trace[n, 3], trace[n, 4] = t, x[0], x[1], x[2], yr
        return np.nan
    nodes = lay[L_NODES]
    e0 = lay[L_EST]                 # estimates: w1, w2, w3 (nodes each), S1, S2, S3, P1, P2
    g0 = lay[L_GAIN]                # gains, same layout: G1, G4, G6 diagonals, G2, G5, G7, G3, G8
    iS = e0 + 3 * nodes
    iP = iS + 3
    inv_d = mem[S_INV_DELTA]

    z1 = x[0] - yr                                                                      # eq. 6
    alpha1 = laws.virtual_law_21(_network(mem, lay, 0, x, t), z1, mem[iS], inv_d, mem[S_C1], mem[iP], yr_dot)
    alpha1_dot = _derivative(mem, S_A1_PREV, alpha1)
    z2 = x[1] - alpha1                                                                  # eq. 7
    alpha2 = laws.virtual_law_22(_network(mem, lay, 1, x, t), z1, z2, mem[iS + 1], inv_d, mem[S_C2], alpha1_dot)
    alpha2_dot = _derivative(mem, S_A2_PREV, alpha2)
    z3 = x[2] - alpha2                                                                  # eq. 8
    u = laws.control_law_23(_network(mem, lay, 2, x, t), z2, z3, mem[iS + 2], inv_d, mem[S_C3], mem[iP + 1], alpha2_dot)
    mem[S_FIRST] = 0.0

    # Adaptive laws (24)-(26), one forward-Euler step over the sample. No rate depends on
    # the estimate it moves, so each estimate is advanced in place.
    dt = mem[S_DT]
    for net in range(3):                                                                # eq. 24, 25, 26: w_i
        z = z1 if net == 0 else (z2 if net == 1 else z3)
        xi_off = lay[L_XI1 + net]
        for j in range(nodes):
            i = net * nodes + j
            mem[e0 + i] += dt * laws.weight_rate(mem[g0 + i], mem[xi_off + j], z)
    s_off = 3 * nodes
    mem[iS] += dt * laws.s_rate(mem[g0 + s_off], z1, inv_d)                             # eq. 24, S1
    mem[iS + 1] += dt * laws.s_rate(mem[g0 + s_off + 1], z2, inv_d)                     # eq. 25, S2
    mem[iS + 2] += dt * laws.s_rate(mem[g0 + s_off + 2], z3, inv_d)                     # eq. 26, S3
    sign = mem[S_P_SIGN]
    mem[iP] += dt * laws.p_rate(mem[g0 + s_off + 3], yr_dot, z1, sign)                  # eq. 24, P1
    mem[iP + 1] += dt * laws.p_rate(mem[g0 + s_off + 4], alpha2_dot, z3, sign)          # eq. 26, P2
    mem[iP] = _clip(mem[iP], mem[S_P1_LO], mem[S_P1_HI])                                # optional box projection
    mem[iP + 1] = _clip(mem[iP + 1], mem[S_P2_LO], mem[S_P2_HI])
    for i in range(3):
        mem[iS + i] = _clip(mem[iS + i], -np.inf, mem[S_S1_HI + i])

    trace[n, 0], trace[n, 1], trace[n, 2], trace[n, 3], trace[n, 4] = t, x[0], x[1], x[2], yr
    trace[n, 5], trace[n, 6], trace[n, 7], trace[n, 8] = z1, z2, z3, u
    trace[n, 9], trace[n, 10], trace[n, 11], trace[n, 12] = alpha1, alpha2, alpha1_dot, alpha2_dot
    return u
