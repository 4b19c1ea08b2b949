"""Departures from the perfectly repeated world of iterative learning: the scenario's
``disturbances`` block, typed, and the realisations it draws, trial by trial.

Iterative learning rests on Assumption 5 (the same initial state every trial) and on a
world that repeats itself. Each part below is off unless the block names it, and each is
implemented once, for every plant (:mod:`ailc.plants.disturbed` puts them between the
controller and the plant):

- ``gust``: a Dryden vertical gust w_g (m/s, positive up), MIL-F-8785C's vertical spectrum
  shaped from white noise; it enters the plant as an angle-of-attack perturbation w_g/V_T
  (reduced model) or as JSBSim's gust wind (``atmosphere/gust-down-fps``);
- ``cosine_gust``: a 1-cosine vertical gust of given amplitude, start and length (the same
  every trial by nature), added to the Dryden gust;
- ``sensor``: per channel (gamma, alpha, q) Gaussian noise, bias, a quantisation step and a
  delay in samples; the controller sees the sensed state, the results keep the true one;
- ``actuator``: a transport delay in samples, a first-order lag and a gain on the applied u;
- ``initial_error``: a per-trial offset of (gamma, alpha, q) and, on JSBSim, of V_T at the
  reset (a deliberate violation of Assumption 5);
- ``turbulence`` and ``wind``: JSBSim's own turbulence models and a steady wind (JSBSim only).

Every random part has a ``seed`` and a ``per_trial`` policy: ``repeat`` draws the same
realisation every trial (a repetitive disturbance, which ILC can in principle learn),
``vary`` draws trial k's from (seed, k) alone, so that a resumed campaign or a sweep case
gives the identical result. Draws use numpy's Generator on a SeedSequence with a spawn key
(part, trial): two parts with the same seed draw independent streams.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ailc.core import schema

__all__ = [
    "Randomness",
    "DrydenGust",
    "CosineGust",
    "SensorSpec",
    "ActuatorSpec",
    "InitialError",
    "Turbulence",
    "Wind",
    "Disturbances",
    "validate",
    "from_config",
    "dryden_filter",
    "vertical_gust",
]

# Stream numbers of the spawn key: one per random part.
_GUST, _SENSOR, _INITIAL, _TURBULENCE = 1, 2, 3, 4
#: JSBSim's milspec severity: index into MIL-F-8785C's probability-of-exceedance curves (Fig. 7)
SEVERITY = {"light": 3, "moderate": 4, "severe": 6}


@dataclass(frozen=True)
class Randomness:
    """The seed and the per-trial policy (``repeat`` or ``vary``) of one random part."""

    seed: int
    per_trial: str = "repeat"

    def sequence(self, stream: int, k: int) -> np.random.SeedSequence:
        """The seed sequence of trial ``k`` (1-based) for part ``stream``; the same for every k
        under ``repeat``."""
        key = 0 if self.per_trial == "repeat" else int(k)
        return np.random.SeedSequence(self.seed, spawn_key=(stream, key))

    def rng(self, stream: int, k: int) -> np.random.Generator:
        """The generator of trial ``k`` for part ``stream``."""
        return np.random.default_rng(self.sequence(stream, k))

    def integer_seed(self, stream: int, k: int) -> int:
        """A 31-bit seed for trial ``k`` (for a simulator's own generator, e.g. JSBSim's)."""
        return int(self.sequence(stream, k).generate_state(1)[0] >> 1)

    def text(self) -> str:
        return f"seed {self.seed}, " + (
            "the same realisation every trial"
            if self.per_trial == "repeat"
            else "a new realisation every trial"
        )


@dataclass(frozen=True)
class DrydenGust:
    """Dryden vertical gust: rms ``sigma_mps`` (m/s), scale length ``length_m`` (m)."""

    sigma_mps: float
    length_m: float
    random: Randomness


@dataclass(frozen=True)
class CosineGust:
    """1-cosine vertical gust: peak ``amplitude_mps`` (m/s, + up) from ``start_s`` for ``length_s`` s."""

    amplitude_mps: float
    start_s: float
    length_s: float

    def sample(self, t: np.ndarray) -> np.ndarray:
        """w(t) = A/2 (1 - cos(2 pi (t - t0)/L)) on [t0, t0 + L], 0 elsewhere (m/s)."""
        s = (t - self.start_s) / self.length_s
        inside = (s >= 0.0) & (s <= 1.0)
        return np.where(inside, 0.5 * self.amplitude_mps * (1.0 - np.cos(2.0 * math.pi * s)), 0.0)


@dataclass(frozen=True)
class SensorSpec:
    """Per channel (gamma, alpha, q): noise sigma, bias (rad, rad, rad/s), quantisation step
    (0: none); a delay of ``delay_samples`` samples on all three."""

    noise: tuple[float, float, float]
    bias: tuple[float, float, float]
    quantum: tuple[float, float, float]
    delay_samples: int
    random: Randomness

    def noise_table(self, n_samples: int, k: int) -> np.ndarray:
        """Trial k's noise at samples 0..n_samples, (n_samples + 1, 3)."""
        rng = self.random.rng(_SENSOR, k)
        return rng.standard_normal((n_samples + 1, 3)) * np.asarray(self.noise)


@dataclass(frozen=True)
class ActuatorSpec:
    """Transport delay (samples), first-order lag time constant ``lag_s`` (s, 0: none) and a
    gain on the applied u (1: none)."""

    delay_samples: int
    lag_s: float
    gain: float

    def lag_pole(self, dt: float) -> float:
        """a = exp(-dt/tau): the lag's ZOH-exact discrete pole (0 without a lag)."""
        return 0.0 if self.lag_s == 0.0 else math.exp(-dt / self.lag_s)


@dataclass(frozen=True)
class InitialError:
    """Largest offsets of the initial state (gamma, alpha, q: rad, rad, rad/s; V_T: m/s),
    drawn uniformly in [-max, max] per trial."""

    max_abs: tuple[float, float, float, float]
    random: Randomness

    def draw(self, k: int) -> np.ndarray:
        """Trial k's offset (gamma, alpha, q, V_T)."""
        return self.random.rng(_INITIAL, k).uniform(-1.0, 1.0, 4) * np.asarray(self.max_abs)


@dataclass(frozen=True)
class Turbulence:
    """JSBSim's own turbulence: ``model`` tustin or dryden (milspec), ``severity`` 1..7
    (index into MIL-F-8785C's probability-of-exceedance curves: 3 light, 4 moderate, 6 severe),
    wind speed at 20 ft ``windspeed_20ft_mps`` (m/s; sets the intensity below 2000 ft)."""

    model: str
    severity: int
    windspeed_20ft_mps: float
    random: Randomness

    def seed(self, k: int) -> int:
        """JSBSim's ``simulation/randomseed`` for trial k."""
        return self.random.integer_seed(_TURBULENCE, k)


@dataclass(frozen=True)
class Wind:
    """A steady wind, m/s, from the north, east and down components (JSBSim NED axes)."""

    north_mps: float
    east_mps: float
    down_mps: float


@dataclass(frozen=True)
class Disturbances:
    """What the scenario's ``disturbances`` block turns on (None: off)."""

    gust: DrydenGust | None = None
    cosine_gust: CosineGust | None = None
    sensor: SensorSpec | None = None
    actuator: ActuatorSpec | None = None
    initial_error: InitialError | None = None
    turbulence: Turbulence | None = None
    wind: Wind | None = None

    def any(self) -> bool:
        return any(getattr(self, f) is not None for f in PARTS)

    def varies(self) -> bool:
        """True when some random part draws a new realisation every trial."""
        return any(
            p is not None and p.random.per_trial == "vary"
            for p in (self.gust, self.sensor, self.initial_error, self.turbulence)
        )

    def rows(self) -> list[tuple[str, str]]:
        """(part, what it does) for the report."""
        out = []
        if self.gust:
            g = self.gust
            out.append(
                (
                    "Dryden vertical gust",
                    f"sigma {g.sigma_mps:g} m/s, scale length {g.length_m:g} m; {g.random.text()}",
                )
            )
        if self.cosine_gust:
            c = self.cosine_gust
            out.append(
                (
                    "1-cosine gust",
                    f"{c.amplitude_mps:g} m/s (+ up) from t = {c.start_s:g} s for "
                    f"{c.length_s:g} s, every trial",
                )
            )
        if self.turbulence:
            t = self.turbulence
            out.append(
                (
                    "JSBSim turbulence",
                    f"{t.model} (milspec), severity {t.severity}, wind at 20 ft "
                    f"{t.windspeed_20ft_mps:g} m/s; {t.random.text()}",
                )
            )
        if self.wind:
            w = self.wind
            out.append(
                ("steady wind", f"north {w.north_mps:g}, east {w.east_mps:g}, down {w.down_mps:g} m/s")
            )
        if self.sensor:
            s = self.sensor
            out.append(
                (
                    "sensor",
                    f"noise sigma {_triple(s.noise)}, bias {_triple(s.bias)}, quantum "
                    f"{_triple(s.quantum)} (gamma rad, alpha rad, q rad/s), delay "
                    f"{s.delay_samples} sample(s); {s.random.text()}",
                )
            )
        if self.actuator:
            a = self.actuator
            out.append(
                (
                    "actuator",
                    f"delay {a.delay_samples} sample(s), first-order lag {a.lag_s:g} s, gain {a.gain:g}",
                )
            )
        if self.initial_error:
            e = self.initial_error
            out.append(
                (
                    "initial-state error",
                    f"uniform within +-{_triple(e.max_abs[:3])} (gamma rad, "
                    f"alpha rad, q rad/s), V_T +-{e.max_abs[3]:g} m/s; "
                    f"{e.random.text()}",
                )
            )
        return out


PARTS = ("gust", "cosine_gust", "sensor", "actuator", "initial_error", "turbulence", "wind")


def _triple(v) -> str:
    return "(" + ", ".join(f"{x:g}" for x in v) + ")"


# ------------------------------------------------------------------ validation

#: at most this many samples of sensor or actuator delay (a ring buffer per trial)
MAX_DELAY_SAMPLES = 100_000


_THREE = {"type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 3}


@schema.with_json(
    {"anyOf": [{"type": "number", "minimum": 0}, {**_THREE, "items": {"type": "number", "minimum": 0}}]}
)
def _channels(path, v) -> list[float]:
    """A non-negative number for all three channels, or a list of three."""
    if isinstance(v, list):
        return schema.number_list(path, v, length=3, ge=0)
    return [schema.non_negative(path, v)] * 3


@schema.with_json({"anyOf": [{"type": "number"}, _THREE]})
def _signed_channels(path, v) -> list[float]:
    if isinstance(v, list):
        return schema.number_list(path, v, length=3)
    return [schema.number(path, v)] * 3


@schema.with_json({"type": "integer", "minimum": 0, "exclusiveMaximum": 2**63})
def _seed(path, v) -> int:
    v = schema.integer(path, v, ge=0)
    if v >= 2**63:
        schema.fail(path, f"must be < 2**63, got {v}")
    return v


@schema.with_json({"type": "integer", "minimum": 0, "maximum": MAX_DELAY_SAMPLES})
def _delay(path, v) -> int:
    v = schema.integer(path, v, ge=0)
    if v > MAX_DELAY_SAMPLES:
        schema.fail(path, f"must be <= {MAX_DELAY_SAMPLES} samples, got {v}")
    return v


@schema.with_json({"anyOf": [{"type": "integer", "minimum": 1, "maximum": 7}, {"enum": list(SEVERITY)}]})
def _severity(path, v) -> int:
    if isinstance(v, str):
        if v not in SEVERITY:
            schema.fail(path, f"must be 1..7 or one of {', '.join(SEVERITY)}; got {schema.show(v)}")
        return SEVERITY[v]
    v = schema.integer(path, v, ge=1)
    if v > 7:
        schema.fail(path, f"must be 1..7 (MIL-F-8785C's probability-of-exceedance curves), got {v}")
    return v


_RANDOM = {"seed": _seed, "per_trial": schema.choice(("repeat", "vary"))}
_SPEC = {
    "gust": schema.fields(
        {"sigma_mps": schema.non_negative, "length_m": schema.positive, **_RANDOM},
        required=("sigma_mps", "seed"),
    ),
    "cosine_gust": schema.fields(
        {"amplitude_mps": schema.number, "start_s": schema.non_negative, "length_s": schema.positive},
        required=("amplitude_mps", "start_s", "length_s"),
    ),
    "sensor": schema.fields(
        {
            "noise": _channels,
            "bias": _signed_channels,
            "quantum": _channels,
            "delay_samples": _delay,
            **_RANDOM,
        }
    ),
    "actuator": schema.fields(
        {"delay_samples": _delay, "lag_s": schema.non_negative, "gain": schema.positive}
    ),
    "initial_error": schema.fields(
        {
            "gamma_rad": schema.non_negative,
            "alpha_rad": schema.non_negative,
            "q_radps": schema.non_negative,
            "VT_mps": schema.non_negative,
            **_RANDOM,
        },
        required=("seed",),
    ),
    "turbulence": schema.fields(
        {
            "model": schema.choice(("tustin", "dryden")),
            "severity": _severity,
            "windspeed_20ft_mps": schema.non_negative,
            **_RANDOM,
        },
        required=("severity", "seed"),
    ),
    "wind": schema.fields({"north_mps": schema.number, "east_mps": schema.number, "down_mps": schema.number}),
}
#: which parts need which plant input (Plant.disturbance_inputs); the others are wrappers
NEEDS = {
    "gust": "gust",
    "cosine_gust": "gust",
    "initial_error": "initial_error",
    "turbulence": "turbulence",
    "wind": "wind",
}


@schema.with_json(lambda: schema.json_schema(schema.fields(_SPEC)))
def validate(path: str, raw, plant_kind: str, plant_inputs: frozenset) -> dict:
    """Check the ``disturbances`` mapping for a plant of kind ``plant_kind`` accepting
    ``plant_inputs``; return it normalised (defaults filled in)."""
    out = schema.mapping(path, raw, _SPEC)
    for part, need in NEEDS.items():
        if part in out and need not in plant_inputs:
            hint = (
                " (on the reduced model, disturbances.gust is a Dryden vertical gust)"
                if part == "turbulence"
                else ""
            )
            schema.fail(f"{path}.{part}", f"the {plant_kind} plant has no {need} input{hint}")
    if out.get("initial_error", {}).get("VT_mps") and "airspeed" not in plant_inputs:
        schema.fail(
            f"{path}.initial_error.VT_mps",
            f"the {plant_kind} model has no airspeed state (Assumption 1 holds V_T exactly)",
        )
    for part in ("gust", "sensor", "initial_error", "turbulence"):
        if part in out:
            out[part].setdefault("per_trial", "repeat")
    if "gust" in out:
        out["gust"].setdefault("length_m", 533.4)
    if "sensor" in out:
        s = out["sensor"]
        for key in ("noise", "bias", "quantum"):
            s.setdefault(key, [0.0, 0.0, 0.0])
        s.setdefault("delay_samples", 0)
        if any(s["noise"]) and "seed" not in s:
            schema.fail(f"{path}.sensor.seed", "is required when sensor.noise is on")
        s.setdefault("seed", 0)
    if "actuator" in out:
        out["actuator"] = {"delay_samples": 0, "lag_s": 0.0, "gain": 1.0, **out["actuator"]}
    if "initial_error" in out:
        out["initial_error"] = {
            "gamma_rad": 0.0,
            "alpha_rad": 0.0,
            "q_radps": 0.0,
            "VT_mps": 0.0,
            **out["initial_error"],
        }
    if "turbulence" in out:
        out["turbulence"].setdefault("model", "tustin")
        out["turbulence"].setdefault("windspeed_20ft_mps", 0.0)
    if "wind" in out:
        out["wind"] = {"north_mps": 0.0, "east_mps": 0.0, "down_mps": 0.0, **out["wind"]}
    return out


def from_config(cfg: dict | None) -> Disturbances:
    """The typed :class:`Disturbances` of a validated block (None or empty: none)."""
    cfg = cfg or {}

    def rnd(c):
        return Randomness(int(c.get("seed", 0)), c.get("per_trial", "repeat"))

    g, c, s, a, e, t, w = (cfg.get(p) for p in PARTS)
    return (
        Disturbances(
            gust=g and DrydenGust(g["sigma_mps"], g["length_m"], rnd(g)),
            cosine_gust=c and CosineGust(c["amplitude_mps"], c["start_s"], c["length_s"]),
            sensor=s
            and SensorSpec(
                tuple(s["noise"]), tuple(s["bias"]), tuple(s["quantum"]), s["delay_samples"], rnd(s)
            ),
            actuator=a and ActuatorSpec(a["delay_samples"], a["lag_s"], a["gain"]),
            initial_error=e
            and InitialError((e["gamma_rad"], e["alpha_rad"], e["q_radps"], e["VT_mps"]), rnd(e)),
            turbulence=t and Turbulence(t["model"], t["severity"], t["windspeed_20ft_mps"], rnd(t)),
            wind=w and Wind(w["north_mps"], w["east_mps"], w["down_mps"]),
        )
        if cfg
        else Disturbances()
    )


# ------------------------------------------------------------------ realisations


def dryden_filter(sigma: float, length: float, V: float, dt: float):
    """The Dryden vertical-gust filter, sampled: (Ad, Bd, C, D) of the ZOH discretisation of

        H_w(s) = sigma sqrt(L/(pi V)) (1 + sqrt(3) (L/V) s) / (1 + (L/V) s)^2      (MIL-F-8785C)

    scaled so that unit-variance white noise in gives a stationary output of variance
    exactly sigma^2 (from the discrete Lyapunov equation), and the stationary covariance P
    of its state. ``sigma`` m/s, ``length`` m, ``V`` m/s, ``dt`` s.
    """
    import scipy.linalg  # deferred (scipy): a scenario without a gust is read without it
    import scipy.signal

    tau = length / V
    num, den = [math.sqrt(3.0) * tau, 1.0], [tau * tau, 2.0 * tau, 1.0]
    A, B, C, D = scipy.signal.tf2ss(num, den)
    Ad, Bd, C, D, _ = scipy.signal.cont2discrete((A, B, C, D), dt, method="zoh")
    P = scipy.linalg.solve_discrete_lyapunov(Ad, Bd @ Bd.T)
    gain = sigma / math.sqrt(float((C @ P @ C.T)[0, 0] + (D @ D.T)[0, 0]))
    return Ad, Bd * gain, C, D * gain, P * gain * gain


def vertical_gust(dist: Disturbances, V: float, dt: float, n: int, k: int) -> np.ndarray | None:
    """Trial k's vertical gust at samples 0..n-1 (m/s, + up), held over each sample; None
    when neither gust is on. The Dryden part starts from its stationary distribution."""
    if dist.gust is None and dist.cosine_gust is None:
        return None
    import scipy.signal  # deferred (scipy)

    w = np.zeros(n)
    if dist.gust is not None and dist.gust.sigma_mps > 0:
        g = dist.gust
        Ad, Bd, C, D, P = dryden_filter(g.sigma_mps, g.length_m, V, dt)
        rng = g.random.rng(_GUST, k)
        x = np.linalg.cholesky(P + 1e-300 * np.eye(len(P))) @ rng.standard_normal(len(P))
        _, y, _ = scipy.signal.dlsim((Ad, Bd, C, D, dt), rng.standard_normal(n), x0=x)
        w += y[:, 0]
    if dist.cosine_gust is not None:
        w += dist.cosine_gust.sample(np.arange(n) * dt)
    return w
