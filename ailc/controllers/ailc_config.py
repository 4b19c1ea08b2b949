"""The AILC's settings (:class:`AILCConfig`) and the scenario's ``controller`` section that
gives them: validation (every key, the gains' lengths following the node count), the typed
configuration, the P boxes from Assumption 3. The controller itself is :mod:`ailc.controllers.ailc`;
what the report says of it, :mod:`ailc.controllers.ailc_findings`. No numba.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from ailc.core import schema
from ailc.core.errors import AILCError
from ailc.plants.facts import Assumption3

__all__ = ["AILCConfig", "validate", "config_from", "section_schema"]


@dataclass
class AILCConfig:
    """AILC settings (units: c_i 1/s; gains as in the paper; widths in the inputs' units).

    ``G1``, ``G4``, ``G6`` are the diagonals of Gamma_1, Gamma_4, Gamma_6 (length ``nodes``);
    the other G's are scalars. ``ranges``/``widths`` map each network input ("gamma", "alpha",
    "q", and "time" when ``time_input``) to its centre range (lo, hi) and RBF width b.
    ``bounds`` are Assumption 3's as the scenario gives them (``controller.bounds``);
    ``P_from_assumption3`` projects P1, P2 on [1/a_iM, 1/a_im] from the bounds in force
    (:meth:`resolved`).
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
    ranges: dict = field(
        default_factory=lambda: {"gamma": (-1.0, 1.0), "alpha": (-1.0, 1.0), "q": (-1.0, 1.0)}
    )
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
    p_sign: str = "lyapunov"  # or "as_printed"
    derivative: str = "filter"  # or "difference"
    tau: float = 0.01  # s, command-filter time constant
    P1_bounds: tuple | None = None  # box projection of P1_hat (lo, hi), or None
    P2_bounds: tuple | None = None
    S_max: tuple | None = None  # upper bounds (S1, S2, S3) of the S_hat projection, or None
    bounds: Assumption3 = field(default_factory=Assumption3)
    P_from_assumption3: bool = False

    NETWORK_INPUTS = (("gamma",), ("gamma", "alpha"), ("alpha", "q"))

    def resolved(self, bounds: Assumption3, source: str = "<scenario>") -> "AILCConfig":
        """The settings flown: with the P boxes [1/a_iM, 1/a_im] from ``bounds`` when
        ``P_from_assumption3`` is set (AILCError when a bound is missing)."""
        if not self.P_from_assumption3:
            return self
        missing = bounds.missing()
        if missing:
            raise AILCError(
                f"{source}: controller.projection.P_from_assumption3: the bounds of Assumption 3 "
                f"lack {', '.join(missing)} (give controller.bounds, or use a plant whose "
                "profile has them)"
            )
        b = bounds
        assert b.a1_min and b.a1_max and b.a3_min and b.a3_max  # (none missing: each a number)
        return dataclasses.replace(
            self, P1_bounds=(1 / b.a1_max, 1 / b.a1_min), P2_bounds=(1 / b.a3_max, 1 / b.a3_min)
        )


# --- the scenario's controller section -------------------------------------------------


@schema.with_json(lambda: schema.json_schema(_BOUNDS))
def _bounds(path, v) -> dict:
    """Assumption 3's bounds (1/s, 1/s^2): each > 0, and a min not above its max (a P box the
    right way round, as in a profile)."""
    b = _BOUNDS(path, v)
    for lo, hi in (("a1_min", "a1_max"), ("a3_min", "a3_max")):
        if lo in b and hi in b and b[lo] > b[hi]:
            schema.fail(f"{path}.{hi}", f"must be >= {path}.{lo} ({b[lo]:g}), got {b[hi]:g}")
    return b


_BOUNDS: schema.Rule = schema.fields(
    {k: schema.positive for k in ("a1_min", "a1_max", "a3_min", "a3_max")},
    doc="Assumption 3's bounds (1/s, 1/s^2), each min <= its max",
)


def _validate(path, v, nodes_default=9) -> dict:
    if not isinstance(v, dict):
        schema.fail(path, f"must be a mapping, got {schema.show(v)}")
    rbf_raw = v.get("rbf") or {}
    nodes = (
        schema.integer(f"{path}.rbf.nodes", rbf_raw.get("nodes", nodes_default), ge=1, limit="nodes")
        if isinstance(rbf_raw, dict)
        else nodes_default
    )
    return _section(nodes)(path, v)


#: the keys the controller section must give
_REQUIRED = ("c1", "c2", "c3", "G1", "G2", "G3", "G4", "G5", "G6", "G7", "G8", "delta_k")


def _section(nodes: int) -> schema.Rule:
    """The validator of the controller section for networks of ``nodes`` nodes."""
    pos, nonneg, interval = schema.positive, schema.non_negative, schema.interval
    dim = schema.fields({"range": interval, "width": pos})
    spec = {
        "c1": pos,
        "c2": pos,
        "c3": pos,
        "G1": schema.gamma_diag(nodes),
        "G2": pos,
        "G3": pos,
        "G4": schema.gamma_diag(nodes),
        "G5": pos,
        "G6": schema.gamma_diag(nodes),
        "G7": pos,
        "G8": pos,
        "rbf": schema.fields(
            {
                "nodes": schema.whole(ge=1, limit="nodes"),
                "range": interval,
                "width": pos,
                "gamma": dim,
                "alpha": dim,
                "q": dim,
                "time": dim,
            }
        ),
        "initial": schema.fields(
            {
                "w1": schema.vector(nodes),
                "w2": schema.vector(nodes),
                "w3": schema.vector(nodes),
                "S1": nonneg,
                "S2": nonneg,
                "S3": nonneg,
                "P1": schema.number,
                "P2": schema.number,
            }
        ),
        "delta_k": schema.fields(
            {"a": pos, "l": schema.whole(ge=2, limit="delta_l"), "floor": nonneg}, required=("a", "l")
        ),
        "p_law_sign": schema.choice(("lyapunov", "as_printed")),
        "derivative": schema.fields({"method": schema.choice(("filter", "difference")), "tau": pos}),
        "bounds": _bounds,
        "projection": schema.fields(
            {
                "P1": interval,
                "P2": interval,
                "P_from_assumption3": schema.boolean,
                "S_max": schema.numbers(length=3, gt=0),
            }
        ),
    }
    return schema.fields(spec, required=_REQUIRED)


def _network_settings(rbf: dict, T: float) -> tuple[dict, dict, bool]:
    """(ranges, widths, time_input) of the networks from the validated ``rbf`` section."""
    nodes = rbf.get("nodes", 9)
    base_range, base_width = rbf.get("range", (-1.0, 1.0)), rbf.get("width", 5.3)
    ranges, widths = {}, {}
    for name in ("gamma", "alpha", "q"):
        d = rbf.get(name, {})
        ranges[name], widths[name] = d.get("range", base_range), d.get("width", base_width)
    time_input = "time" in rbf
    if time_input:
        ranges["time"] = rbf["time"].get("range", (0.0, T))
        widths["time"] = rbf["time"].get("width", T / max(nodes - 1, 1))
    return ranges, widths, time_input


def _config(c: dict, T: float) -> AILCConfig:
    rbf = c.get("rbf", {})
    nodes = rbf.get("nodes", 9)
    ranges, widths, time_input = _network_settings(rbf, T)
    init = c.get("initial", {})
    zeros = np.zeros(nodes)
    dk, der, proj = c["delta_k"], c.get("derivative", {}), c.get("projection", {})
    if proj.get("P_from_assumption3") and ("P1" in proj or "P2" in proj):
        schema.fail(
            "controller.projection.P_from_assumption3",
            "give either P1/P2 boxes or P_from_assumption3, not both",
        )
    return AILCConfig(
        c1=c["c1"],
        c2=c["c2"],
        c3=c["c3"],
        G1=c["G1"],
        G2=c["G2"],
        G3=c["G3"],
        G4=c["G4"],
        G5=c["G5"],
        G6=c["G6"],
        G7=c["G7"],
        G8=c["G8"],
        nodes=nodes,
        ranges=ranges,
        widths=widths,
        time_input=time_input,
        w1_0=init.get("w1", zeros),
        w2_0=init.get("w2", zeros),
        w3_0=init.get("w3", zeros),
        S_0=tuple(init.get(k, 0.1) for k in ("S1", "S2", "S3")),
        P_0=tuple(init.get(k, 0.01) for k in ("P1", "P2")),
        delta_a=dk["a"],
        delta_l=dk["l"],
        delta_floor=dk.get("floor", 0.0),
        p_sign=c.get("p_law_sign", "lyapunov"),
        derivative=der.get("method", "filter"),
        tau=der.get("tau", 0.01),
        P1_bounds=proj.get("P1"),
        P2_bounds=proj.get("P2"),
        S_max=tuple(proj["S_max"]) if "S_max" in proj else None,
        bounds=Assumption3.from_mapping(c.get("bounds")),
        P_from_assumption3=proj.get("P_from_assumption3", False),
    )


def validate(path: str, raw) -> dict:
    """The validated ``controller`` section (without ``type``)."""
    return _validate(path, raw)


def config_from(validated: dict, T: float) -> AILCConfig:
    """The typed configuration from a validated section (``T``: trial length, s)."""
    return _config(validated, T)


def section_schema() -> schema.Rule:
    """The validator of the section, with its JSON Schema (networks of 9 nodes)."""
    return _section(9)
