"""JSBSim as an AILC plant: a trimmed jet, flown one JSBSim time step per sample.

The scenario's ``plant:`` mapping (without ``type``) is::

    aircraft: "737"                 # a shipped profile, or a profile's path (jsbsim_bridge.profile)
    overrides:                      # optional: any profile keys, merged on top
      flight_condition: {altitude_ft: 30000}

Input ``u`` (rad) is the nose-up elevator deflection as a deviation from the trimmed
elevator; the measured state is ``(gamma, alpha - alpha_trim, q)`` (rad, rad, rad/s).
The plant trims once (JSBSim's trim); every :meth:`JSBSimPlant.reset` then starts from that
trimmed state restored through JSBSim's initial condition (:func:`~jsbsim_bridge.fdm.restore_trim`),
which gives bit-identical trials (Assumption 5), where it flies as the trim does (checked when the
plant is built, :data:`START_TOL`), else it re-trims before every trial; a PI autothrottle holds
the airspeed (Assumption 1).
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import math
import os
import pathlib
import shutil
import tempfile
import weakref
import xml.etree.ElementTree as ET
from typing import TYPE_CHECKING, Any

import jsbsim
import numpy as np

from ailc.core import schema
from ailc.core.catalog import is_name, name_or_path_json, resolve
from ailc.core.errors import AILCError, ScenarioError
from ailc.core.units import FT
from ailc.kernels.types import Kernel
from ailc.plants.base import Plant
from ailc.plants.facts import Assumption3, MapTarget, ModelParams, PlantFacts, TrimResult
from jsbsim_bridge.envelope import classify_exit, exit_message
from jsbsim_bridge.fdm import (
    TrimFailure,
    TrimPoint,
    hold_trimmed_ic,
    open_fdm,
    probe_elevator,
    probe_elevator_steady,
    read_trim,
    restore_trim,
    retrim,
    set_flight_condition,
    write_reset_file,
)
from jsbsim_bridge.findings import COMPANION
from jsbsim_bridge.layout import READ, TELEMETRY_LABELS, TELEMETRY_UNITS, TrialState, kernel_params
from jsbsim_bridge.linearise import cached, reduced_model
from jsbsim_bridge.profile import SCHEMA as PROFILE_SCHEMA
from jsbsim_bridge.profile import AircraftProfile, load_profile

if TYPE_CHECKING:
    from ailc.plants.disturbances import Turbulence, Wind

__all__ = ["JSBSimPlant"]

#: values of s = elevator-cmd-norm + pitch-trim-cmd-norm at which the profile's elevator
#: mapping is checked against the model when a plant is built
_PROBE_SUMS = (-1.5, -1.0, -0.75, -0.5, -0.25, -0.1, 0.0, 0.1, 0.25, 0.4, 0.5, 0.75, 1.0, 1.5)
#: the sums held in flight when the profile declares an actuator lag or hysteresis (in this order)
_STEADY_SUMS = (0.0, 0.25, 0.5, -0.25, -0.5, 0.0)
_PLANT_KEYS = ("aircraft", "overrides")
_MAP_KEYS = (
    "rad_per_norm_neg",
    "rad_per_norm_pos",
    "norm_sum_min",
    "norm_sum_max",
    "bias_rad",
    "clip_rad",
    "hysteresis_rad",
)
#: the private model folders in the system's temporary folder: ailc-jsbsim-<pid>-<random>
_WORK_PREFIX = "ailc-jsbsim-"
#: a trial starts from the restored trim (no re-trim) when, flown open loop for START_CHECK_S seconds
#: with the trimmed controls held, it stays within START_TOL of the trim's own flight at every step
#: (gamma, alpha, q, theta and the elevator in rad and rad/s; V_T and altitude relative to them).
#: Measured over 20 s: the 737, A320 and global5000 within 2e-15, the f16 within 1.3e-13 (its
#: fly-by-wire's scheduler filter is left 5e-9 apart); the c172x's propeller is 1e-8 off (re-trimmed).
START_CHECK_S, START_TOL = 1.0, 1e-12
#: how a trial starts (in the resume digest: a campaign begun with another start never resumes with
#: this one; the re-trim before every trial, the start before this one, differs from it by ~1e-13)
START_METHOD = "trimmed once, restored (re-trimmed where the restore does not fly as the trim)"


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's live process
        return True
    return True


def remove_stale_work_folders(tmp: pathlib.Path | None = None) -> list[pathlib.Path]:
    """Remove the private model folders that killed processes left in the temporary folder
    (named with their pid; those of live processes and of other users stay). Returns them."""
    removed = []
    for p in pathlib.Path(tmp or tempfile.gettempdir()).glob(f"{_WORK_PREFIX}*"):
        pid = p.name[len(_WORK_PREFIX) :].split("-", 1)[0]
        if pid.isdigit() and int(pid) != os.getpid() and not _pid_alive(int(pid)) and p.is_dir():
            shutil.rmtree(p, ignore_errors=True)
            if not p.exists():
                removed.append(p)
    return removed


@functools.cache
def _first_plant_in_process() -> None:
    remove_stale_work_folders()


@functools.cache
def _model_files_digest(model: str, model_dir: str | None = None) -> str:
    """sha256 of the content of JSBSim model ``model``'s folder (the wheel's, or the user's
    ``model_dir``) and of the engine and thruster files its model file names (what the plant
    flies besides the profile)."""
    root = pathlib.Path(jsbsim.get_default_root_dir())
    folder = root / "aircraft" / model if model_dir is None else pathlib.Path(model_dir)
    h = hashlib.sha256()
    files = sorted(p for p in folder.rglob("*") if p.is_file())
    try:
        names = {
            e.get("file")
            for e in ET.parse(folder / f"{model}.xml").getroot().iter()
            if e.tag in ("engine", "thruster") and e.get("file")
        }
    except (OSError, ET.ParseError):
        names = set()
    files += sorted(root / "engine" / f"{n}.xml" for n in names if (root / "engine" / f"{n}.xml").is_file())
    for p in files:
        name = p.relative_to(folder if p.is_relative_to(folder) else root)
        h.update(str(name).encode() + b"\0" + p.read_bytes() + b"\0")
    return h.hexdigest()


@functools.cache
def _code_digest() -> str:
    """sha256 of the bridge modules that make the trimmed start and the linearisation."""
    here = pathlib.Path(__file__).resolve().parent
    return hashlib.sha256(
        b"".join((here / f).read_bytes() for f in ("fdm.py", "linearise.py", "plant.py", "layout.py"))
    ).hexdigest()


class JSBSimPlant(Plant):
    """A JSBSim jet trimmed at its profile's flight condition (see the module docstring).

    Parameters
    ----------
    profile : AircraftProfile
    dt : float
        Sample period = JSBSim time step, s.
    run_dir : pathlib.Path or None
        Where JSBSim may write output (nothing is written); a temporary folder if None.
    """

    kind = "jsbsim"
    jit = False
    trial_columns = ("max_abs_dV", "sat_steps", "thr_limited")
    telemetry_labels = TELEMETRY_LABELS
    telemetry_units = TELEMETRY_UNITS
    disturbance_inputs = frozenset({"gust", "initial_error", "airspeed", "turbulence", "wind"})
    companion = COMPANION
    sampled_only = "JSBSim is a discrete-time simulator: fly it sampled"
    trims = True
    has_twin = True
    profile_key = "aircraft"
    default_dt = 1.0 / 120.0  # JSBSim's own rate (its models are tuned at 120 Hz)
    simulators = ("jsbsim",)

    def __init__(self, profile: AircraftProfile, dt: float, run_dir: pathlib.Path | None = None):
        if isinstance(dt, bool) or not isinstance(dt, (int, float)) or not (math.isfinite(dt) and dt > 0):
            raise AILCError(f"the JSBSim time step dt must be a positive number of seconds, got {dt!r}")
        self.profile = profile
        self.dt = float(dt)
        self._state = TrialState()
        # the jsbsim.FGFDMExec, None once closed: typed Any, as every use runs on an open plant (after
        # _require_open, or while constructing) and narrowing it at each use would touch every path
        self._fdm: Any = None
        self._kernel: Kernel | None = None
        self._gust: list[float] | None = None  # gust-down per sample (ft/s)
        self._offset: np.ndarray | None = None
        self._turbulence: Turbulence | None = None
        self._wind: Wind | None = None
        self._k = 1
        self._reset_file: pathlib.Path | None = None  # the flight condition, bit for bit (_first_trim)
        self._moved = False  # the last start was perturbed: the initial condition moved
        self._restores = False  # a trial starts from the restored trim (else a re-trim)
        self.start_rule = ""
        _first_plant_in_process()
        self._work = pathlib.Path(tempfile.mkdtemp(prefix=f"{_WORK_PREFIX}{os.getpid()}-"))  # model copy
        self._remove_work = weakref.finalize(self, shutil.rmtree, self._work, True)
        try:
            output_dir = self._work if run_dir is None else pathlib.Path(run_dir)
            output_dir.mkdir(parents=True, exist_ok=True)
            try:
                self._fdm = open_fdm(
                    profile.model,
                    dt=self.dt,
                    work_dir=self._work,
                    output_dir=output_dir,
                    aero_scale=profile.aero_scale,
                    model_dir=None if profile.model_dir is None else pathlib.Path(profile.model_dir),
                )
            except KeyError as err:
                raise profile.error(
                    f"aero_scale.{err.args[0]}",
                    f"JSBSim model {profile.model!r} has no aerodynamic function of that name",
                ) from None
            self._check_properties()
            set_flight_condition(self._fdm, profile.flight)
            for name, value in profile.properties.items():
                self._fdm[name] = value
            self._check_elevator_map()
            self._trimmed = self._first_trim()
            self.reset()
        except BaseException:
            self.close()
            raise

    # ------------------------------------------------------------------ construction

    @classmethod
    def from_config(
        cls,
        cfg: dict,
        *,
        dt: float,
        run_dir: pathlib.Path | None,
        source: str | None,
        T: float | None = None,
        base_dir: pathlib.Path | None = None,
    ) -> "JSBSimPlant":
        """Build from a scenario's ``plant`` mapping (without ``type``); see the module docstring.

        ``T`` (trial duration, s) is accepted for the common plant factory and not needed here.
        Profile errors name the profile file; scenario errors name ``source`` (None: the
        caller attributes them). A relative profile path is read from ``base_dir``.
        """
        return cls(cls._profile_from_config(cfg, source, base_dir), dt, run_dir)

    @classmethod
    def provenance(cls, cfg: dict, base_dir: pathlib.Path | None = None) -> dict:
        """The resolved aircraft profile (overrides applied), the model files' digest, JSBSim's
        version and how a trial starts: what, besides the scenario, determines the flight (for the
        resume digest)."""
        p = cls._profile_from_config(cfg, None, base_dir)
        profile = dataclasses.asdict(p)
        for key in ("source", "origin"):
            profile.pop(key)
        return {
            "profile": profile,
            "model_files": _model_files_digest(p.model, p.model_dir),
            "jsbsim": jsbsim.__version__,
            "start": START_METHOD,
        }

    @classmethod
    def config_schema(cls):
        """The ``plant`` section: ``aircraft`` (a shipped name or a profile's path), ``overrides``
        (profile keys), as JSON Schema (checked by :meth:`validate_config`)."""
        js = {
            "type": "object",
            "required": ["aircraft"],
            "additionalProperties": False,
            "properties": {
                "aircraft": {
                    **name_or_path_json("aircraft"),
                    "description": "a shipped aircraft (737) or a profile's path",
                },
                "overrides": {**schema.partial_json(PROFILE_SCHEMA), "description": "profile keys replaced"},
            },
        }
        return schema.Rule(schema.anything, js)

    @classmethod
    def file_schemas(cls) -> dict:
        """The aircraft profile (:data:`jsbsim_bridge.profile.SCHEMA`)."""
        return {"profile": PROFILE_SCHEMA}

    @classmethod
    def validate_config(cls, path: str, cfg, *, base_dir: pathlib.Path | None = None) -> dict:
        """Check a ``plant`` mapping and its profile without building an FDM; raise ScenarioError.

        Returns the mapping with a relative ``aircraft`` path made absolute (a shipped name
        stays a name), so that it reads the same from any folder. Not checked without the
        FDM: that profile ``properties`` exist, the elevator mapping against the model, and
        the trim.
        """
        cls._profile_from_config(cfg, None, base_dir)
        out = dict(cfg)
        name = out["aircraft"]
        if isinstance(name, str) and not is_name(name):
            out["aircraft"] = os.path.abspath(resolve("aircraft", name, base_dir, "plant.aircraft", None))
        return out

    @classmethod
    def map_target(cls, cfg: dict, *, base_dir: pathlib.Path | None = None):
        """What ``ailc trim`` and ``ailc envelope`` map for ``cfg`` (a ``plant`` mapping): an
        :class:`ailc.plants.facts.MapTarget` (the profile's condition, bounds and envelope)."""
        p = cls._profile_from_config(cfg, None, base_dir)
        env = p.envelope
        band = (
            f"V_T + [{env.speed_band_mps[0]:g}, {env.speed_band_mps[1]:g}] m/s (follows the condition)"
            if env.speed_band_mps
            else f"[{env.speed_min_mps:g}, {env.speed_max_mps:g}] m/s (absolute)"
        )
        text = (
            f"alpha in [{env.alpha_min_rad:g}, {env.alpha_max_rad:g}] rad, height above ground >= "
            f"{env.min_agl_m:g} m, true airspeed {band}"
        )
        return MapTarget(
            p.label(),
            p.flight.VT_mps,
            p.flight.altitude_ft,
            p.flight.gamma_deg,
            Assumption3.from_mapping(dataclasses.asdict(p.bounds) if p.bounds else None),
            text,
            floor_ft=env.min_agl_m / FT,
        )

    @classmethod
    def trim_condition(
        cls,
        cfg: dict,
        VT_mps: float,
        altitude_ft: float,
        *,
        base_dir: pathlib.Path | None = None,
        linearise: bool = False,
    ):
        """Trim the profile of ``cfg`` (a ``plant`` mapping) at true airspeed ``VT_mps`` (m/s) and
        altitude ``altitude_ft`` (ft), its own gamma and a relative speed band moved along
        (:meth:`AircraftProfile.at_condition`); with ``linearise``, also JSBSim's linearisation
        there. Returns an :class:`ailc.plants.facts.TrimResult` (a failed trim is a result with its
        reason, not an error); a bad profile raises ScenarioError."""
        profile = cls._profile_from_config(cfg, None, base_dir).at_condition(VT_mps, altitude_ft)
        el = profile.elevator
        try:
            plant = cls(profile, 1 / 120)
        except TrimFailure as err:
            t = err.trim
            if t is None:
                return TrimResult(VT_mps, altitude_ft, False, False, reason=err.reason)
            return TrimResult(
                VT_mps,
                altitude_ft,
                True,
                False,
                t.alpha_rad,
                el.sign * t.elevator_pos_rad,
                t.throttles[0],
                t.gamma_rad,
                err.reason,
            )
        try:
            t = plant.trim
            model = plant.linearise() if linearise else None
        finally:
            plant.close()
        return TrimResult(
            VT_mps,
            altitude_ft,
            True,
            True,
            t.alpha_rad,
            el.sign * t.elevator_pos_rad,
            t.throttles[0],
            t.gamma_rad,
            "",
            model,
        )

    @staticmethod
    def _profile_from_config(cfg: dict, source: str | None, base_dir: pathlib.Path | None) -> AircraftProfile:
        if not isinstance(cfg, dict):
            raise ScenarioError("plant", f"must be a mapping, got {cfg!r}", source)
        for key in cfg:
            if key not in _PLANT_KEYS:
                raise ScenarioError(
                    f"plant.{key}", f"unknown key (expected one of: {', '.join(_PLANT_KEYS)})", source
                )
        if "aircraft" not in cfg:
            raise ScenarioError(
                "plant.aircraft",
                'missing (a shipped aircraft such as "737", or the path of a profile)',
                source,
            )
        overrides = cfg.get("overrides")
        if overrides is not None and not isinstance(overrides, dict):
            raise ScenarioError(
                "plant.overrides", f"must be a mapping of profile keys, got {overrides!r}", source
            )
        return load_profile(
            cfg["aircraft"], overrides, source=source, key="plant.aircraft", base_dir=base_dir
        )

    def _check_properties(self) -> None:
        pm = self._fdm.get_property_manager()
        for name in self.profile.properties:
            if not pm.hasNode(name):
                raise self.profile.error(
                    f"properties.{name}", f"JSBSim model {self.profile.model!r} has no such property"
                )

    def _check_elevator_map(self) -> None:
        """Compare the profile's elevator mapping with the model's pitch channel: statically (as
        during a trim: actuator lag and hysteresis bypassed, to 1e-9 rad), and, when the profile
        declares an actuator lag or hysteresis, in flight after holding each command for
        1 s (the steady state, to half the hysteresis width + 1e-6 rad)."""
        el = self.profile.elevator
        checks = [("", probe_elevator(self._fdm, list(_PROBE_SUMS)), 1e-9)]
        if el.lag_per_s is not None or el.hysteresis_rad:
            checks.append(
                (
                    " held for 1 s",
                    probe_elevator_steady(self._fdm, list(_STEADY_SUMS)),
                    0.5 * el.hysteresis_rad + 1e-6,
                )
            )
        for how, measured_all, tol in checks:
            for s, measured in zip(_PROBE_SUMS if not how else _STEADY_SUMS, measured_all):
                expected = el.position_rad(s)
                if not abs(measured - expected) <= tol:
                    raise self.profile.error(
                        [f"elevator.{k}" for k in _MAP_KEYS] + ["model"],
                        f"the profile's elevator mapping does not match JSBSim model {self.profile.model!r}: "
                        f"at elevator-cmd-norm + pitch-trim-cmd-norm = {s:g}{how} the model gives "
                        f"elevator-pos-rad {measured:.6g}, the profile {expected:.6g} "
                        f"(tolerance {tol:.3g} rad)",
                        fallback="elevator",
                    )

    def _trim(self) -> TrimPoint:
        """Re-trim at the profile's flight condition; a failure is an AILCError, never a flown trial."""
        p = self.profile
        try:
            retrim(self._fdm, p.properties, p.elevator)
        except TrimFailure as err:
            raise TrimFailure(
                f"{p.label()}: JSBSim could not trim the {p.model} at {p.flight.text()} "
                f"({err.reason}); `ailc trim {p.source}` maps where it trims",
                err.reason,
            ) from None
        return read_trim(self._fdm)

    def _first_trim(self) -> TrimPoint:
        """Trim once at the profile's flight condition (JSBSim's trim) and decide how a trial starts:
        from that trim restored (:func:`restore_trim`) when it flies as the trim does
        (:data:`START_TOL`), else by a re-trim before every trial (:attr:`start_rule` says which).
        Returns the trim."""
        fdm = self._fdm
        self._reset_file = write_reset_file(fdm, self.profile.flight, self._work / "ailc_reset.xml")
        trimmed = self._trim()
        self._check_trim(trimmed)
        steps = max(1, round(START_CHECK_S / self.dt))
        flown = _fly_held(fdm, steps)
        hold_trimmed_ic(fdm, trimmed.alpha_rad)
        restore_trim(fdm, self.profile.properties, trimmed.pitch_trim_norm, trimmed.throttles)
        off = float(np.max(np.abs(_fly_held(fdm, steps) - flown) / np.maximum(1.0, np.abs(flown))))
        self._restores = off <= START_TOL
        if self._restores:
            self.start_rule = (
                "trimmed once; every trial starts from that trim restored (initial condition, "
                "controls, engines at their steady state)"
            )
        else:
            fdm.get_ic().load(str(self._reset_file), False)  # back to the flight condition, bit for bit
            self.start_rule = (
                f"re-trimmed before every trial (the trim restored flies {off:.2g} apart from "
                f"it within {START_CHECK_S:g} s, more than {START_TOL:g})"
            )
        return trimmed

    def _check_trim(self, t: TrimPoint) -> None:
        p, env, el = self.profile, self.profile.envelope, self.profile.elevator
        where = f"{p.label()}: the {p.model} trimmed at {p.flight.text()}"
        values = (t.VT_mps, t.gamma_rad, t.alpha_rad, t.elevator_pos_rad, *t.throttles)

        def refuse(reason: str) -> TrimFailure:
            return TrimFailure(f"{where} {reason}", reason, t)

        if not all(math.isfinite(v) for v in values):
            raise refuse("has a non-finite trim state")
        if max(t.throttles) != min(t.throttles):
            raise refuse(f"has different trimmed throttles {t.throttles}; the autothrottle drives all alike")
        # A profile's own condition is checked against the band when it is read; a map's point is not.
        if not env.speed_min_mps < p.flight.VT_mps < env.speed_max_mps:
            raise refuse(
                f"is asked for V_T = {p.flight.VT_mps:g} m/s, not inside the envelope's speed band "
                f"({env.speed_min_mps:g}, {env.speed_max_mps:g}) m/s: on its edge the trim's last "
                "digits decide, and a trial leaves the band at once"
            )
        code, value = classify_exit(env, t.gamma_rad, t.alpha_rad, t.q_radps, t.VT_mps, t.agl_m)
        if code:
            raise refuse(f"starts outside its envelope: {exit_message(code, value, env)}")
        up0 = el.sign * t.elevator_pos_rad
        if not -el.nose_down_limit_rad < up0 < el.nose_up_limit_rad:
            raise refuse(
                f"needs a nose-up elevator of {up0:.4f} rad, outside the limits "
                f"[-{el.nose_down_limit_rad:g}, {el.nose_up_limit_rad:g}] rad"
            )

    # ------------------------------------------------------------------ Plant contract

    def reset(self) -> np.ndarray:
        """Back to the trimmed state (restored, or re-trimmed: :attr:`start_rule`; bit-identical every
        time), restart the autothrottle and limiter; return x0.

        The trim is in still air; then the initial-state error (if any) is applied, the steady
        wind switched on and JSBSim's turbulence seeded for the trial (:meth:`begin_trial`)."""
        self._require_open()
        fdm = self._fdm
        self._start_trimmed()
        self.start = self.trim if self._offset is None else self._perturb(self._offset)
        if self._wind is not None:
            w = self._wind
            fdm["atmosphere/wind-north-fps"] = w.north_mps / FT
            fdm["atmosphere/wind-east-fps"] = w.east_mps / FT
            fdm["atmosphere/wind-down-fps"] = w.down_mps / FT
        if self._turbulence is not None:
            t = self._turbulence
            fdm["atmosphere/turb-type"] = 4 if t.model == "tustin" else 3
            fdm["atmosphere/turbulence/milspec/severity"] = t.severity
            fdm["atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps"] = t.windspeed_20ft_mps / FT
            fdm["simulation/randomseed"] = t.seed(self._k)  # seeded after the trim: repeats exactly
        self._state.start(self.trim)
        self._kernel = None  # made at the first kernel() of this trial (numba: when it flies)
        s = self.start
        return np.array([s.gamma_rad, s.alpha_rad - self.trim.alpha_rad, s.q_radps])

    def _start_trimmed(self) -> None:
        """The trimmed start in still air, unperturbed (:attr:`start_rule`); sets :attr:`trim`."""
        fdm = self._fdm
        if self._turbulence is not None:
            fdm["atmosphere/turb-type"] = 0  # JSBSim's trim fails in Tustin turbulence
        if self._moved:  # an earlier trial (or a linearisation) moved the IC: back to it
            fdm.get_ic().load(str(self._reset_file), False)
            if self._restores:
                hold_trimmed_ic(fdm, self._trimmed.alpha_rad)
            self._moved = False
        if self._gust is not None or self._wind is not None:  # trim in still air
            for name in ("gust-down-fps", "wind-north-fps", "wind-east-fps", "wind-down-fps"):
                fdm[f"atmosphere/{name}"] = 0.0
        if self._restores:
            t = self._trimmed
            restore_trim(fdm, self.profile.properties, t.pitch_trim_norm, t.throttles)
            self.trim = read_trim(fdm)
        else:
            self.trim = self._trim()
        self._check_trim(self.trim)

    def _perturb(self, dx: np.ndarray) -> TrimPoint:
        """Move the trimmed state by dx = (gamma, alpha, q, V_T) through JSBSim's initial
        condition (engines and controls stay as trimmed); the next trim starts from the
        unperturbed condition again. Returns the perturbed state."""
        fdm, names = self._fdm, ("ic/gamma-rad", "ic/alpha-rad", "ic/q-rad_sec", "ic/vt-fps")
        saved = [fdm[n] for n in names]
        t = self.trim
        for name, value in zip(
            names, (t.gamma_rad + dx[0], t.alpha_rad + dx[1], t.q_radps + dx[2], (t.VT_mps + dx[3]) / FT)
        ):
            fdm[name] = value
        fdm.run_ic()
        self._moved = True
        start = read_trim(fdm)
        for name, value in zip(names, saved):
            fdm[name] = value
        return start

    def begin_trial(self, k: int) -> None:
        self._k = int(k)

    def nominal_gamma(self) -> float:
        """The trimmed gamma (rad; the start is bit-identical every time), without the initial-state
        error."""
        self.reset()
        return float(self.trim.gamma_rad)

    def airspeed(self) -> float:
        return self.trim.VT_mps

    def set_gust(self, w_up_mps) -> None:
        """Vertical gust (m/s, + up) per sample, written to ``atmosphere/gust-down-fps``."""
        self._gust = None if w_up_mps is None else [-float(w) / FT for w in w_up_mps]

    def set_initial_error(self, dx) -> None:
        self._offset = None if dx is None or not np.any(dx) else np.asarray(dx, dtype=float)

    def set_atmosphere(self, turbulence, wind) -> None:
        self._turbulence, self._wind = turbulence, wind

    def kernel(self) -> Kernel:
        """``(step, handle, params)``: the compiled step through JSBSim's C++ entry points (else a
        :class:`~ailc.plants.base.SplitStep`, the property I/O in Python), the trial state, the
        constants (jsbsim_bridge.kernel)."""
        self._require_open()
        if self._kernel is None:
            # deferred (numba): building and resetting the plant (ailc validate) import none
            from jsbsim_bridge import fastpaths  # noqa: F401  (declares the cached loops of the native step)
            from jsbsim_bridge.kernel import make_kernel

            params = kernel_params(self.profile, self.trim, self.dt)
            self._kernel = make_kernel(self._fdm, params, self._state, len(self.trim.throttles), self._gust)
        return self._kernel

    @property
    def fdm(self) -> jsbsim.FGFDMExec:
        """The flying FDM (for benchmarks and inspection; the plant owns it)."""
        self._require_open()
        return self._fdm

    def initial_condition(self) -> np.ndarray:
        """The state the last reset started the trial in, absolute: VT (m/s), altitude (m), gamma,
        alpha, theta (rad), q (rad/s), elevator position (rad), pitch trim and throttles (1)."""
        t = self.start
        return np.array(
            [
                t.VT_mps,
                t.altitude_m,
                t.gamma_rad,
                t.alpha_rad,
                t.theta_rad,
                t.q_radps,
                t.elevator_pos_rad,
                t.pitch_trim_norm,
                *t.throttles,
            ]
        )

    def trial_metrics(self, telem: np.ndarray) -> dict:
        """max_abs_dV: largest |V_T - V_T trim| (m/s, Assumption 1); sat_steps: samples with the elevator
        limited; thr_limited: samples with the throttle at 0 or 1 (the autothrottle cannot act)."""
        if len(telem) == 0:
            return {"max_abs_dV": float("nan"), "sat_steps": 0, "thr_limited": 0}
        thr = telem[:, 3]
        return {
            "max_abs_dV": float(np.max(np.abs(telem[:, 0] - self.trim.VT_mps))),
            "sat_steps": int(np.count_nonzero(telem[:, 5])),
            "thr_limited": int(np.count_nonzero((thr <= 0.0) | (thr >= 1.0))),
        }

    def linearise(self) -> ModelParams:
        """JSBSim's linearisation at this plant's trimmed start, in reduced-model terms: computed on
        a fresh plant of this configuration, once per configuration and start, and kept by their
        digest (:func:`jsbsim_bridge.linearise.cached`).

        Never on this plant's own FDM: FGLinearization leaves state behind that a restart does not
        clear, so a plant that had flown, then linearised with the cache empty, flew its next trials
        differently (in the 12th digit) from one that found the linearisation cached, and a sweep's
        reused plant gave other bytes on a cold cache than on a warm one."""
        self._require_open()
        return cached(self._linearisation_key(), self._linearise_fresh)

    def _linearise_fresh(self) -> ModelParams:
        """:meth:`_linearise_here` on a fresh plant of this profile and dt, closed after."""
        fresh = JSBSimPlant(self.profile, self.dt)
        try:
            return fresh._linearise_here()
        finally:
            fresh.close()

    def _linearise_here(self) -> ModelParams:
        """FGLinearization at the trimmed start in still air, from the flight condition's own initial
        condition (as on a freshly trimmed FDM), on this FDM, which then restarts (only for a plant
        made for it: :meth:`linearise`)."""
        fdm = self._fdm
        self._start_trimmed()
        fdm.get_ic().load(str(self._reset_file), False)
        self._moved = True  # (the linearisation sets the initial condition's states)
        try:
            return reduced_model(fdm, self.trim, self.profile.elevator)
        finally:
            fdm.set_dt(self.dt)
            self.reset()

    def _linearisation_key(self) -> str:
        """sha256 of what determines the linearisation: JSBSim's version, the model files, the
        resolved profile, dt, how a trial starts, the trimmed start and the bridge's own code."""
        profile = dataclasses.asdict(self.profile)
        for key in ("source", "origin"):
            profile.pop(key)
        parts = {
            "jsbsim": jsbsim.__version__,
            "model_files": _model_files_digest(self.profile.model, self.profile.model_dir),
            "profile": profile,
            "dt": repr(self.dt),
            "restores": self._restores,
            "start": dataclasses.asdict(self._trimmed),
            "code": _code_digest(),
        }
        return hashlib.sha256(json.dumps(parts, sort_keys=True, default=repr).encode()).hexdigest()

    def status_message(self, code: int) -> str:
        return exit_message(code, self._state.offending, self.profile.envelope)

    def u_range(self) -> tuple[float, float]:
        """(u_min, u_max): the range of u (rad, nose-up deviation from the trimmed elevator)."""
        el, up0 = self.profile.elevator, self.profile.elevator.sign * self.trim.elevator_pos_rad
        return -el.nose_down_limit_rad - up0, el.nose_up_limit_rad - up0

    def facts(self, *, linearise: bool = False) -> PlantFacts:
        """Facts for the report. SI units: trim VT_trim m/s; altitude_trim_m m, altitude_trim_ft
        ft; gamma_trim, alpha_trim, theta_trim rad; elevator_trim rad (fcs/elevator-pos-rad,
        JSBSim sign: + is nose down); throttle_trim 1; limits rad from neutral, u range rad
        from trim, rate limit rad/s; envelope and bounds as in the profile."""
        p, t = self.profile, self.trim
        trim = {
            "VT_trim": t.VT_mps,
            "altitude_trim_m": t.altitude_m,
            "altitude_trim_ft": t.altitude_m / FT,
            "gamma_trim": t.gamma_rad,
            "alpha_trim": t.alpha_rad,
            "theta_trim": t.theta_rad,
            "elevator_trim": t.elevator_pos_rad,
            "pitch_trim_norm": t.pitch_trim_norm,
            "throttle_trim": t.throttles[0],
        }
        u_min, u_max = self.u_range()
        details = {
            "aircraft": p.source,
            "model": p.model,
            "description": p.description,
            "jsbsim_version": jsbsim.__version__,
            "engines": len(t.throttles),
            "elevator": {
                **dataclasses.asdict(p.elevator),
                "u_max_rad": u_max,
                "u_min_rad": u_min,
                "telemetry": "applied deflection read back from fcs/elevator-pos-rad",
            },
            "autothrottle": dataclasses.asdict(p.autothrottle),
            "envelope": dataclasses.asdict(p.envelope),
            "properties": dict(p.properties),
        }
        model = self.linearise() if linearise else None
        return PlantFacts(
            kind=self.kind,
            label=f"JSBSim {p.model}",
            dt=self.dt,
            x0=(t.gamma_rad, 0.0, t.q_radps),
            u_range=(u_min, u_max),
            bounds=Assumption3.from_mapping(dataclasses.asdict(p.bounds) if p.bounds else None),
            model=model,
            trim=trim,
            rows=self._rows(model),
            details=details,
            source=p.source,
            alpha_range=(p.envelope.alpha_min_rad - t.alpha_rad, p.envelope.alpha_max_rad - t.alpha_rad),
            u_hysteresis=p.elevator.hysteresis_rad or 0.0,
        )

    def _rows(self, model: ModelParams | None) -> tuple[tuple[str, str], ...]:
        """Rows about the plant for the report: trim point, elevator range, autothrottle, model."""
        p, t, el, at = self.profile, self.trim, self.profile.elevator, self.profile.autothrottle
        u_min, u_max = self.u_range()
        rows = [
            (
                "plant",
                f"JSBSim {p.model} ({p.source}), trimmed at V_T = {t.VT_mps:.5g} m/s, "
                f"{t.altitude_m / FT:.6g} ft, gamma = {t.gamma_rad:.3g} rad, "
                f"alpha = {t.alpha_rad:.4g} rad; dt = {self.dt:.5g} s "
                f"(one JSBSim step per sample); {self.start_rule}",
            ),
            (
                "states and input",
                "x = (gamma, alpha - alpha_trim, q); u = nose-up elevator deviation "
                f"from trim, limited to [{u_min:.4g}, {u_max:.4g}] rad"
                + (f", rate <= {el.rate_limit_radps:g} rad/s" if el.rate_limit_radps else ""),
            ),
            (
                "autothrottle (Assumption 1)",
                f"PI on all engines, kp = {at.kp}, ki = {at.ki} (throttle per m/s, per m)",
            ),
        ]
        if model is not None:
            rows.append(("linearised reduced model", model.summary()))
        return tuple(rows)

    def close(self) -> None:
        """Release the FDM and the private model folder. Idempotent."""
        self._state.release()  # (before the FDM the native step points into goes)
        self._fdm = self._kernel = None
        self._remove_work()

    def _require_open(self) -> None:
        if self._fdm is None:
            raise AILCError("the JSBSim plant is closed")


def _fly_held(fdm: jsbsim.FGFDMExec, steps: int) -> np.ndarray:
    """(steps, len(READ)): what the step reads after each of ``steps`` fdm.run() calls with the
    controls as they are (:data:`jsbsim_bridge.layout.READ`: gamma, alpha, q, V_T, altitude, theta,
    the elevator)."""
    pm = fdm.get_property_manager()
    nodes = []
    for path in READ:
        node = pm.get_node(path)
        assert node is not None  # (READ's properties are JSBSim's own: every model has them)
        nodes.append(node.get_double_value)
    out = np.empty((steps, len(nodes)))
    for n in range(steps):
        fdm.run()
        out[n] = [get() for get in nodes]
    return out
