"""The Plant contract that the reduced model and the JSBSim bridge honour.

A plant is sampled. Rules for an implementation (checked by :func:`check_plant`):

1. :meth:`Plant.reset` puts the plant in the trial's initial state (Assumption 5) and
   returns the measured state ``(gamma, alpha, q)`` (rad, rad, rad/s), shape (3,), finite.
2. :meth:`Plant.kernel` returns a :class:`~ailc.kernels.types.Kernel` ``(step, handle, params)``
   with ``step(handle, params, u, n, x, telem) -> int``: advance one sample period ``dt`` with
   ``u`` (rad, nose-up pitch-control deflection) held, write the measured state into ``x``
   (3,) and the telemetry into row ``n`` of ``telem`` (N, len(telemetry_labels)), in
   :attr:`Plant.telemetry_units`; return 0, or a positive status that
   :meth:`Plant.status_message` explains (the trial is then stopped as diverged).
3. Two roll-outs after :meth:`Plant.reset` are bit-identical.
4. When :attr:`Plant.jit` is true, ``step`` is numba-compiled and the whole trial runs
   compiled (:mod:`ailc.flying.trial`); otherwise the same trial loop runs as plain Python.
   A Python plant whose arithmetic is compiled and only its simulator I/O is not gives a
   :class:`~ailc.kernels.types.SplitStep` as ``step``: the same complete step, split into a
   compiled ``pre`` (before the I/O), the Python ``io`` and a compiled ``post``, so that the
   trial loop can fuse ``post``, the controller and the next ``pre`` into one compiled call.
5. :meth:`Plant.facts` describes the plant (:class:`~ailc.plants.facts.PlantFacts`).

Optional abilities have defaults here: :meth:`Plant.initial_condition` (the absolute
initial state, for the Assumption-5 check), :meth:`Plant.linearise` (the plant's reduced
model), :meth:`Plant.trial_metrics` and :attr:`Plant.trial_columns` (extra per-trial
numbers). Disturbance inputs (:mod:`ailc.plants.disturbances`), each declared in
:attr:`Plant.disturbance_inputs`: :meth:`Plant.set_gust`, :meth:`Plant.set_initial_error`,
:meth:`Plant.set_atmosphere`, with :meth:`Plant.begin_trial` (trial k's random seeds),
:meth:`Plant.airspeed` and :meth:`Plant.true_state` (what a sensor model hid from the
controller). Capabilities, declared by the class: :attr:`Plant.continuous` (a continuous-time
model for ``time.mode: continuous``), :attr:`Plant.trims` (``ailc trim`` and ``ailc envelope``
map it), :attr:`Plant.has_twin` (``ailc compare`` identifies a reduced twin from it).
What a plant adds to judging and reporting (its learning bar, findings, report sections,
figures, warnings) is its :attr:`Plant.companion` (:mod:`ailc.plants.companion`), not this contract.
A plant class is registered under its :attr:`Plant.kind` in the entry-point group
``ailc.plants`` (:mod:`ailc.core.registry`) and built from a scenario by
:meth:`Plant.from_config` after :meth:`Plant.validate_config`.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from pathlib import Path
from typing import Any

import numpy as np

from ailc.core import schema
from ailc.kernels.types import Kernel
from ailc.plants.companion import NO_COMPANION, PlantCompanion
from ailc.plants.facts import ModelParams, PlantFacts

__all__ = ["Plant", "check_plant"]


class Plant(ABC):
    """Abstract sampled plant; see the module docstring for the contract."""

    #: registry name ("reduced", "jsbsim")
    kind: str = "plant"
    #: sample period, s
    dt: float
    #: True when :meth:`kernel` returns a numba-compiled step function
    jit: bool = False
    #: names of the telemetry columns written by ``step`` (may be empty), and their units
    telemetry_labels: tuple[str, ...] = ()
    telemetry_units: tuple[str, ...] = ()
    #: extra per-trial columns that :meth:`trial_metrics` returns (added to trials.csv)
    trial_columns: tuple[str, ...] = ()
    #: disturbance inputs the plant accepts: "gust", "initial_error", "airspeed" (an initial
    #: V_T error), "turbulence", "wind"
    disturbance_inputs: frozenset = frozenset()
    #: what the plant adds to judging and reporting (:mod:`ailc.plants.companion`): nothing by default
    companion: PlantCompanion = NO_COMPANION
    #: capability: a continuous-time model (``time.mode: continuous``); else why it flies sampled only
    continuous: bool = False
    sampled_only: str = "a sampled plant: fly it sampled"
    #: capability: ``ailc trim`` and ``ailc envelope`` map it (classmethods ``map_target`` and
    #: ``trim_condition``)
    trims: bool = False
    #: capability: ``ailc compare`` identifies a reduced twin from it and flies both
    has_twin: bool = False
    #: the key of its scenario section that names an aircraft profile (a shipped name or a file);
    #: None: it reads none. ``ailc init``, ``identify``, ``trim`` take such a profile for this plant.
    profile_key: str | None = None
    #: the sample period (s) a scenario of it starts from when none is given (``ailc init``)
    default_dt: float | None = None
    #: the installed distributions it simulates with, whose versions every result of it records
    #: (``summary.json``'s ``provenance``: :func:`ailc.core.version.provenance`), e.g. ``("jsbsim",)``
    simulators: tuple[str, ...] = ()

    # --- building -------------------------------------------------------------------
    @classmethod
    @abstractmethod
    def validate_config(cls, path: str, cfg: Any, *, base_dir: Path | None = None) -> dict:
        """Check a scenario's ``plant`` mapping (without ``type``); return it normalised.

        Raise :class:`~ailc.core.errors.ScenarioError` naming the key under ``path``. Relative paths
        in it are read from ``base_dir`` (:mod:`ailc.core.catalog`); the normalised mapping names
        files so that it reads the same from any folder.
        """

    @classmethod
    def config_schema(cls):
        """The validator of the ``plant`` section (without ``type``) that carries its JSON Schema
        (:func:`ailc.core.schema.json_schema`, read by ``ailc schema``); default: anything."""
        return schema.anything

    @classmethod
    def file_schemas(cls) -> dict:
        """Validators of the other files the plant reads, by kind (e.g. ``{"profile": ...}``),
        for ``ailc schema KIND``; default: none."""
        return {}

    @classmethod
    @abstractmethod
    def from_config(
        cls,
        cfg: dict,
        *,
        dt: float,
        T: float | None,
        run_dir: Path | None,
        source: str,
        base_dir: Path | None = None,
    ) -> "Plant":
        """Build from a validated ``plant`` mapping; ``T`` is the trial length (s)."""

    @classmethod
    def provenance(cls, cfg: dict, base_dir: Path | None = None) -> dict:
        """What determines the plant besides its validated ``plant`` mapping ``cfg`` (without
        ``type``): the content of files it reads, a simulator's version, as plain JSON data for
        the resume digest. Nothing by default."""
        return {}

    # --- the contract ---------------------------------------------------------------
    @abstractmethod
    def reset(self) -> np.ndarray:
        """Return the plant to the trial's initial state; return the measured state (3,)."""

    @abstractmethod
    def kernel(self) -> Kernel:
        """The per-sample :class:`Kernel` (rule 2 of the module docstring)."""

    @abstractmethod
    def facts(self, *, linearise: bool = False) -> PlantFacts:
        """Facts about the plant; ``linearise`` asks for ``model`` even where it is costly."""

    def status_message(self, code: int) -> str:
        """Explain a non-zero status code returned by ``step``."""
        return f"plant status {code}"

    # --- optional abilities ---------------------------------------------------------
    def initial_condition(self) -> np.ndarray | None:
        """The full initial state after the last :meth:`reset`, for the Assumption-5 check.

        None (the default) means the measured initial state says it all; a plant that
        measures deviations from a trim it recomputes at each reset returns the absolute state.
        """
        return None

    def nominal_gamma(self) -> float:
        """The flight-path angle (rad) of the plant's undisturbed initial state, the same every
        trial whatever initial-state error or sensor model a trial has: where a reference with
        ``offset: initial`` starts. By default a reset's measured gamma (a plant with an
        initial-error input overrides it)."""
        return float(self.reset()[0])

    def linearise(self) -> ModelParams | None:
        """The plant's small-perturbation model in reduced-model terms, or None if it has none."""
        return None

    def begin_trial(self, k: int) -> None:
        """Prepare trial k = 1, 2, ... before its reset (e.g. seed a simulator's own turbulence)."""

    def airspeed(self) -> float:
        """The true airspeed the trial flies at (m/s): what turns a gust into an angle of attack."""
        raise NotImplementedError(f"the {self.kind} plant does not say its airspeed")

    def set_gust(self, w_up_mps: np.ndarray | None) -> None:
        """A vertical gust (m/s, + up) for each sample of the coming trials (None: none)."""
        raise NotImplementedError(f"the {self.kind} plant has no gust input")

    def set_initial_error(self, dx: np.ndarray | None) -> None:
        """An offset (gamma rad, alpha rad, q rad/s, V_T m/s) of the state at the next resets."""
        raise NotImplementedError(f"the {self.kind} plant has no initial-error input")

    def set_atmosphere(self, turbulence, wind) -> None:
        """The simulator's own turbulence and a steady wind (:mod:`ailc.plants.disturbances` types)."""
        raise NotImplementedError(f"the {self.kind} plant has no atmosphere of its own")

    def true_state(self, telem: np.ndarray) -> np.ndarray | None:
        """The true state (N, 3) behind the measured one, from the trial's telemetry; None (the
        default) when the controller saw the true state."""
        return None

    def trial_metrics(self, telem: np.ndarray) -> dict:
        """Per-trial figures from the trial's telemetry (N, n_tel), keyed by ``trial_columns``."""
        return {}

    @property
    def unwrapped(self) -> "Plant":
        """The plant itself (a :class:`~ailc.plants.wrappers.PlantWrapper` gives the one inside)."""
        return self

    def close(self) -> None:
        """Release resources (an FDM, files). Idempotent."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    # Convenience for tests and interactive use; the campaign loop uses kernel().
    def step(self, u: float, n: int = 0, telem: np.ndarray | None = None) -> tuple[np.ndarray, int]:
        """Advance one sample with ``u`` held; return (measured state, status)."""
        step, handle, params = self.kernel()
        x = np.empty(3)
        if telem is None:
            telem = np.empty((n + 1, len(self.telemetry_labels)))
        status = step(handle, params, float(u), n, x, telem)
        return x, int(status)


def check_plant(plant: Plant, n_steps: int = 50, u: float = 0.01) -> None:
    """Check that ``plant`` honours the contract (in the spirit of Gymnasium's ``check_env``).

    Raises ``AssertionError`` naming what failed: reset returns a finite (3,) state; ``dt``
    is positive; the kernel returns status 0 and finite states on a small constant input;
    two roll-outs after reset are bit-identical (Assumption 5 in its strongest form);
    telemetry labels and units agree; the facts name the plant and its dt.
    """
    assert plant.dt > 0, f"dt must be > 0, got {plant.dt}"
    assert len(plant.telemetry_labels) == len(plant.telemetry_units), (
        "telemetry labels/units differ in length"
    )

    def rollout():
        x0 = np.asarray(plant.reset(), dtype=float)
        assert x0.shape == (3,), f"reset() must return shape (3,), got {x0.shape}"
        assert np.all(np.isfinite(x0)), f"reset() returned a non-finite state {x0}"
        step, handle, params = plant.kernel()
        xs = np.empty((n_steps, 3))
        telem = np.zeros((n_steps, len(plant.telemetry_labels)))
        x = np.empty(3)
        for n in range(n_steps):
            status = step(handle, params, u, n, x, telem)
            assert status == 0, f"step {n} returned status {status}: {plant.status_message(status)}"
            xs[n] = x
        assert np.all(np.isfinite(xs)), "non-finite state during roll-out"
        return x0, xs, telem

    a = rollout()
    b = rollout()
    for name, p, q in zip(("initial state", "states", "telemetry"), a, b):
        assert np.array_equal(p, q), (
            f"two roll-outs after reset differ in {name}: max diff {np.max(np.abs(p - q))}"
        )
    facts = plant.facts()
    assert isinstance(facts, PlantFacts), f"facts() must return PlantFacts, got {type(facts).__name__}"
    assert facts.kind == plant.kind and facts.dt == plant.dt, "facts() must name the plant's kind and dt"
