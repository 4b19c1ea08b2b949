"""Creating a JSBSim FDM quietly, without network sockets or stray files, and trimming it.

Three hazards of the jsbsim 1.3.3 wheel are handled here:

* Console noise: JSBSim prints a banner and model details even at debug level 0.
  :func:`silence_jsbsim` installs a logger that prints nothing (once per process, before
  the first FDM, and keeps a reference to it); :func:`retrim` has it record the trim's own
  report meanwhile, so that a failed trim says why (:func:`trim_failure_reason`).
* Network sockets: some bundled models declare I/O elements that open sockets when the
  FDM initialises (``run_ic``), whatever ``disable_output()`` says. The 737 has
  ``<input port="5137"/>`` (telnet, TCP) and ``<input port="5139" type="QTJSBSIM">`` (UDP);
  c172x and c310 have ``<output type="SOCKET">``. :func:`socket_free_model` builds a private
  aircraft folder whose model file has every top-level ``<input>`` and ``<output>`` element
  removed (the other files of the model folder are linked), and :func:`open_fdm` loads the
  model from there, with the engine and systems folders of the wheel.
* Files: models may write output files (global5000.csv); the output path is set to the
  caller's folder before loading, and with the ``<output>`` elements gone nothing is written.
"""

from __future__ import annotations

import contextlib
import math
import pathlib
import re
import shutil
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import jsbsim

from ailc.core.errors import AILCError
from ailc.core.interrupt import from_c
from ailc.core.units import FT
from jsbsim_bridge.profile import ElevatorMap, FlightCondition

__all__ = [
    "STRIPPED_ELEMENTS",
    "silence_jsbsim",
    "socket_free_model",
    "open_fdm",
    "set_flight_condition",
    "probe_elevator",
    "probe_elevator_steady",
    "retrim",
    "hold_trimmed_ic",
    "restore_trim",
    "write_reset_file",
    "TrimPoint",
    "read_trim",
    "TrimFailure",
    "TrimAxis",
    "parse_trim_report",
    "trim_failure_reason",
]

#: top-level elements of a model file that are removed: all JSBSim I/O (sockets, files)
STRIPPED_ELEMENTS = ("input", "output")


class _QuietLogger(jsbsim.FGLogger):
    """An FGLogger that prints nothing; while :attr:`record` is a list, messages go into it."""

    record: list[str] | None = None

    def set_level(self, level):
        pass

    def file_location(self, filename, line):
        pass

    def message(self, message):
        if self.record is not None:
            self.record.append(message)

    def format(self, format):
        pass

    def flush(self):
        pass


from_c(_QuietLogger)  # JSBSim calls it from C++: a Ctrl-C must not be raised inside it

_LOGGER: _QuietLogger | None = None


def silence_jsbsim() -> None:
    """Install the silent logger (idempotent; the module keeps the reference JSBSim needs)."""
    global _LOGGER
    if _LOGGER is None:
        _LOGGER = _QuietLogger()
        jsbsim.set_logger(_LOGGER)


@contextlib.contextmanager
def _recording(fdm: jsbsim.FGFDMExec):
    """Collect JSBSim's console messages meanwhile (a list, filled in as they come), at debug level
    1 (the trim's report is written only above 0)."""
    silence_jsbsim()
    assert _LOGGER is not None  # (silence_jsbsim installed it)
    messages: list[str] = []
    _LOGGER.record = messages
    fdm.debug_lvl = 1
    try:
        yield messages
    finally:
        fdm.debug_lvl = 0
        _LOGGER.record = None


def _link_or_copy(src: pathlib.Path, dst: pathlib.Path) -> None:
    try:
        dst.symlink_to(src, target_is_directory=src.is_dir())
    except OSError:
        if src.is_dir():
            shutil.copytree(src, dst)
        else:
            shutil.copy2(src, dst)


def socket_free_model(
    model: str,
    dest: pathlib.Path,
    aero_scale: dict[str, float] | None = None,
    model_dir: pathlib.Path | None = None,
) -> pathlib.Path:
    """Write ``dest/aircraft/<model>/`` with the model file stripped of I/O; return ``dest/aircraft``.

    The model is the jsbsim wheel's ``aircraft/<model>/``, or the user's folder ``model_dir``
    holding ``<model>.xml``. The model file is parsed and rewritten without its top-level
    :data:`STRIPPED_ELEMENTS`; every other file and folder of the model's folder is symlinked
    (copied where links are not allowed), so relative references (``Systems/``, autopilot
    files) still resolve.
    ``aero_scale`` multiplies named ``<function>`` elements of ``<aerodynamics>`` (a name
    matches the full property or its last part: ``CLalpha``) by a factor: the function's
    expression becomes ``<product><value>factor</value>expression</product>``. A name the
    model lacks raises KeyError(name).
    """
    src_dir = (
        pathlib.Path(model_dir)
        if model_dir is not None
        else pathlib.Path(jsbsim.get_default_root_dir()) / "aircraft" / model
    )
    dst_dir = dest / "aircraft" / model
    dst_dir.mkdir(parents=True, exist_ok=True)
    for entry in src_dir.iterdir():
        if entry.name != f"{model}.xml" and not (dst_dir / entry.name).exists():
            _link_or_copy(entry.resolve(), dst_dir / entry.name)
    tree = ET.parse(src_dir / f"{model}.xml")
    root = tree.getroot()
    for child in list(root):
        if child.tag in STRIPPED_ELEMENTS:
            root.remove(child)
    _scale_functions(root, aero_scale or {})
    tree.write(dst_dir / f"{model}.xml", encoding="utf-8", xml_declaration=True)
    return dest / "aircraft"


def _scale_functions(root: ET.Element, scales: dict[str, float]) -> None:
    functions = {}
    for aero in root.iter("aerodynamics"):
        for fn in aero.iter("function"):
            name = fn.get("name", "")
            functions[name] = functions[name.rsplit("/", 1)[-1]] = fn
    for name, factor in scales.items():
        scaled = functions.get(name)
        if scaled is None:
            raise KeyError(name)
        expression = [c for c in scaled if c.tag != "description"]
        product = ET.SubElement(scaled, "product")
        ET.SubElement(product, "value").text = repr(float(factor))
        for c in expression:
            scaled.remove(c)
            product.append(c)


def open_fdm(
    model: str,
    *,
    dt: float,
    work_dir: pathlib.Path,
    output_dir: pathlib.Path,
    aero_scale: dict[str, float] | None = None,
    model_dir: pathlib.Path | None = None,
) -> jsbsim.FGFDMExec:
    """Load JSBSim model ``model`` (from the wheel, or from the user's folder ``model_dir``)
    socket-free (private copy in ``work_dir``), time step ``dt`` (s), with ``aero_scale``
    applied (:func:`socket_free_model`).

    ``output_dir`` receives anything JSBSim would write (nothing, with the I/O stripped).
    """
    silence_jsbsim()
    root = pathlib.Path(jsbsim.get_default_root_dir())
    aircraft_dir = socket_free_model(model, work_dir, aero_scale, model_dir)
    fdm = jsbsim.FGFDMExec(None)
    # JSBSim's debug level (one for the process) 0: above it every step and initial-condition run
    # reports to the logger, a call into Python each (nothing is computed differently)
    fdm.debug_lvl = 0
    fdm.set_output_path(str(output_dir))
    if not fdm.load_model_with_paths(model, str(aircraft_dir), str(root / "engine"), str(root / "systems")):
        raise AILCError(f"JSBSim could not load aircraft model {model!r}")
    fdm.set_dt(dt)
    return fdm


def set_flight_condition(fdm: jsbsim.FGFDMExec, flight: FlightCondition) -> None:
    """Make ``flight`` the initial condition that every reset returns to, and initialise."""
    fdm["ic/h-sl-ft"] = flight.altitude_ft
    fdm["ic/vt-fps"] = flight.VT_mps / FT
    fdm["ic/gamma-deg"] = flight.gamma_deg
    fdm.run_ic()


def write_reset_file(fdm: jsbsim.FGFDMExec, flight: FlightCondition, path: pathlib.Path) -> pathlib.Path:
    """Write ``flight`` as a JSBSim version-2 reset file (absolute position, attitude, velocity
    and body rates) at ``path``.

    Setting ``ic/`` properties back after a perturbation does not restore the initial
    condition bit for bit (its setters derive from the current state: 1e-13 ft/s left in
    u). Loading this file before a trim does, whatever the history (measured: a trim after a
    perturbed trial equals a fresh plant's, and the plain path's, exactly).
    """
    lat, lon = float(fdm["ic/lat-geod-rad"]), float(fdm["ic/long-gc-rad"])
    g = math.radians(flight.gamma_deg)
    v = flight.VT_mps / FT
    path.write_text(
        '<?xml version="1.0"?>\n<initialize name="ailc" version="2.0">\n'
        f'  <position frame="ECEF"><longitude unit="RAD">{lon!r}</longitude>'
        f'<latitude unit="RAD" type="geodetic">{lat!r}</latitude>'
        f'<altitudeMSL unit="FT">{float(flight.altitude_ft)!r}</altitudeMSL></position>\n'
        f'  <orientation unit="RAD" frame="LOCAL"><roll>0.0</roll><pitch>{g!r}</pitch><yaw>0.0</yaw>'
        "</orientation>\n"
        f'  <velocity unit="FT/SEC" frame="LOCAL"><x>{v * math.cos(g)!r}</x><y>0.0</y>'
        f"<z>{-v * math.sin(g)!r}</z></velocity>\n"
        '  <attitude_rate unit="RAD/SEC" frame="BODY"><roll>0.0</roll><pitch>0.0</pitch><yaw>0.0</yaw>'
        "</attitude_rate>\n</initialize>\n"
    )
    return path


def probe_elevator(fdm: jsbsim.FGFDMExec, sums: list[float]) -> list[float]:
    """``fcs/elevator-pos-rad`` (rad) for each s = ``fcs/elevator-cmd-norm`` (pitch trim 0).

    Each point evaluates the flight controls once through ``run_ic`` with the trim status
    set, so that actuators (the f16's rate-limited kinematic) jump to their command as
    during a trim. Leaves the commands at 0; call :func:`retrim` afterwards.
    """
    out = []
    fdm.set_trim_status(True)
    try:
        for s in sums:
            fdm["fcs/elevator-cmd-norm"] = s
            fdm["fcs/pitch-trim-cmd-norm"] = 0.0
            fdm.run_ic()
            out.append(fdm["fcs/elevator-pos-rad"])
    finally:
        fdm.set_trim_status(False)
        fdm["fcs/elevator-cmd-norm"] = 0.0
    return out


class TrimFailure(AILCError):
    """JSBSim could not trim, or the trim is not one the plant may fly: ``reason`` in words;
    ``trim`` the trimmed state when JSBSim trimmed (None when it did not)."""

    def __init__(self, message: str, reason: str, trim: "TrimPoint | None" = None):
        super().__init__(message)
        self.reason, self.trim = reason, trim


def probe_elevator_steady(fdm: jsbsim.FGFDMExec, sums: list[float], seconds: float = 1.0) -> list[float]:
    """``fcs/elevator-pos-rad`` (rad) after holding each s = ``fcs/elevator-cmd-norm`` (pitch
    trim 0) for ``seconds`` of flight from the initial condition: the actuator's steady
    state, through its lag and hysteresis (which :func:`probe_elevator` bypasses). The
    sums are visited in the given order (hysteresis depends on it). Leaves the commands at
    0; call :func:`retrim` afterwards."""
    out = []
    steps = max(1, int(round(seconds / fdm.get_delta_t())))
    try:
        for s in sums:
            fdm.run_ic()
            fdm["fcs/elevator-cmd-norm"] = s
            fdm["fcs/pitch-trim-cmd-norm"] = 0.0
            for _ in range(steps):
                fdm.run()
            out.append(fdm["fcs/elevator-pos-rad"])
    finally:
        fdm["fcs/elevator-cmd-norm"] = 0.0
    return out


def _reset_flying(fdm: jsbsim.FGFDMExec, properties: dict[str, float]) -> None:
    """Every model back to its initial state, engines running, gear up, elevator command 0,
    ``properties`` set: where a trim (:func:`retrim`) and a restored start (:func:`restore_trim`)
    both begin."""
    fdm.reset_to_initial_conditions(0)
    fdm["propulsion/set-running"] = -1
    fdm["gear/gear-cmd-norm"] = 0.0
    fdm["fcs/elevator-cmd-norm"] = 0.0
    for name, value in properties.items():
        fdm[name] = value


def retrim(fdm: jsbsim.FGFDMExec, properties: dict[str, float], elevator: ElevatorMap | None = None) -> None:
    """Return to the initial condition and trim there, identically every time (Assumption 5).

    ``reset_to_initial_conditions`` alone loses the trim (engines stop, pitch trim and
    throttles go to 0), and restoring saved trim values is not bit-identical; re-trimming
    from the reset state is. Engines running, gear up, elevator command 0, ``properties``
    set, then a longitudinal trim. Raises :class:`TrimFailure` when it fails, with the
    reason read from JSBSim's trim report (:func:`trim_failure_reason`, with ``elevator``,
    the profile's elevator channel).
    """
    _reset_flying(fdm, properties)
    with _recording(fdm) as log:
        try:
            fdm["simulation/do_simple_trim"] = 0
            failed = fdm["simulation/trim-completed"] != 1.0
        except jsbsim.TrimFailureError:
            failed = True
    if failed:
        reason = trim_failure_reason("".join(log), elevator)
        raise TrimFailure(f"trim failed: {reason}", reason)


def hold_trimmed_ic(fdm: jsbsim.FGFDMExec, alpha_rad: float) -> None:
    """Make the FDM's initial condition the trimmed one, as JSBSim's trim holds it in its own copy
    at the end (FGTrim: body rates 0, then the angle of attack ``alpha_rad`` set, the flight-path
    angle, speed and position kept): what :func:`restore_trim` starts from. The setters derive
    from the current condition, so call it once on the condition the trim started from (the
    flight condition, or its reset file loaded)."""
    for name in ("ic/p-rad_sec", "ic/q-rad_sec", "ic/r-rad_sec"):
        fdm[name] = 0.0
    fdm["ic/alpha-rad"] = alpha_rad


def restore_trim(
    fdm: jsbsim.FGFDMExec, properties: dict[str, float], pitch_trim_norm: float, throttles: tuple[float, ...]
) -> None:
    """Start from the trimmed state without trimming, through JSBSim's own machinery: every model
    back to its initial state and the trimmed initial condition (:func:`hold_trimmed_ic`), engines
    running, gear up, ``properties`` set, the trimmed pitch trim and ``throttles``, then, in trim
    mode (actuators at their command, as during a trim), the initial condition run, the engines
    brought to their steady state at the throttles (as the trim's throttle axis does) and the
    condition run again with their thrust. Identical every time (the order of :func:`retrim`,
    without the trim's iterations); :class:`~jsbsim_bridge.plant.JSBSimPlant` checks once per
    plant that it flies as the trim does."""
    _reset_flying(fdm, properties)
    fdm["fcs/pitch-trim-cmd-norm"] = pitch_trim_norm
    for i, throttle in enumerate(throttles):
        fdm[f"fcs/throttle-cmd-norm[{i}]"] = throttle
    fdm.set_trim_status(True)
    try:
        fdm.run_ic()
        fdm.get_propulsion().get_steady_state()
        fdm.run_ic()
    finally:
        fdm.set_trim_status(False)


@dataclass(frozen=True)
class TrimAxis:
    """One line of JSBSim's trim report: a control (``Throttle``) at ``value`` (its unit:
    deg for the angle of attack, 1 for throttle and pitch trim), the acceleration it trims
    (``udot``) left at ``residual``, its ``tolerance``, and whether it passed."""

    control: str
    value: float
    state: str
    residual: float
    tolerance: float
    passed: bool


_AXIS_LINE = re.compile(
    r"^\s*(?P<control>[A-Za-z][A-Za-z ]*?)\s*:\s*(?P<value>\S+)\s+(?P<state>\w+)\s*:\s*"
    r"(?P<residual>\S+)\s+Tolerance:\s*(?P<tol>\S+)\s+(?P<ok>Passed|Failed)",
    re.M,
)
_UNTRIMMABLE = re.compile(r"Sorry, (\w+) doesn't appear to be trimmable")


def parse_trim_report(text: str) -> tuple[list[str], list[TrimAxis]]:
    """(accelerations JSBSim called untrimmable, the report's axis lines) from the text JSBSim
    logs during a trim."""
    axes = []
    for m in _AXIS_LINE.finditer(text):
        try:
            axes.append(
                TrimAxis(
                    m["control"],
                    float(m["value"]),
                    m["state"],
                    float(m["residual"]),
                    float(m["tol"]),
                    m["ok"] == "Passed",
                )
            )
        except ValueError:
            continue
    return _UNTRIMMABLE.findall(text), axes


#: what each trimmed acceleration balances, and its unit in JSBSim's report
_MEANING = {
    "wdot": "lift cannot balance the weight",
    "udot": "thrust cannot balance the drag",
    "qdot": "the pitching moment cannot be balanced",
}
_UNIT = {"wdot": "ft/s^2", "udot": "ft/s^2", "qdot": "rad/s^2"}


def _value(a: TrimAxis) -> str:
    return f"{a.value:g}{' deg' if a.control.startswith('Angle') else ''}"


#: the trim's controls at the end of their range: (control, value at the limit, words)
_LIMIT_WORDS = (
    ("Throttle", 1.0, "throttle at full (1): not enough thrust"),
    ("Throttle", 0.0, "throttle at idle (0): too much thrust, or too little drag"),
)


def trim_failure_reason(text: str, elevator: ElevatorMap | None = None) -> str:
    """Why a trim failed, in words, from JSBSim's trim report ``text``: the axes that did not
    converge (the acceleration left and the control's last value) and the controls at a limit
    (throttle at 0 or 1; pitch trim at the end of the range of s = elevator-cmd-norm +
    pitch-trim-cmd-norm that moves the elevator: ``elevator``'s, else [-1, 1])."""
    lo, hi = (-1.0, 1.0) if elevator is None else (elevator.norm_sum_min, elevator.norm_sum_max)
    sign = -1 if elevator is None else elevator.sign
    untrimmable, axes = parse_trim_report(text)
    if not axes:
        return "JSBSim's trim did not complete (no trim report)"
    failed = [a for a in axes if not a.passed]
    words = [
        f"{_MEANING.get(a.state, a.state)} ({a.state} not trimmable; {a.control.lower()} ended at "
        f"{_value(a)})"
        for a in failed
        if a.state in untrimmable
    ]
    rest = [
        f"{a.state} {a.residual:.3g} {_UNIT.get(a.state, '')} ({a.control.lower()} {_value(a)})"
        for a in failed
        if a.state not in untrimmable
    ]
    if rest:
        words.append("not converged: " + ", ".join(rest))
    for a in axes:
        for control, at, text_ in _LIMIT_WORDS:
            if a.control == control and abs(a.value - at) <= 0.005:
                words.append(text_)
        if a.control == "Pitch Trim" and (a.value <= lo + 0.005 or a.value >= hi - 0.005):
            side = "nose-up" if a.value * sign > 0 else "nose-down"
            words.append(f"pitch trim {a.value:g} at the end of its range: the elevator at its {side} limit")
    return "; ".join(words) or "JSBSim's trim failed"


@dataclass(frozen=True)
class TrimPoint:
    """The trimmed state as JSBSim reports it (SI units: m/s, m, rad, rad/s)."""

    VT_mps: float
    altitude_m: float
    agl_m: float
    gamma_rad: float
    alpha_rad: float
    theta_rad: float
    q_radps: float
    #: fcs/elevator-pos-rad (positive = nose down on the bundled jets)
    elevator_pos_rad: float
    #: fcs/pitch-trim-cmd-norm
    pitch_trim_norm: float
    #: fcs/throttle-cmd-norm[i] for every engine
    throttles: tuple[float, ...]


def read_trim(fdm: jsbsim.FGFDMExec) -> TrimPoint:
    """Read the trimmed state of ``fdm`` (call right after :func:`retrim`)."""
    n = fdm.get_propulsion().get_num_engines()
    return TrimPoint(
        VT_mps=fdm["velocities/vt-fps"] * FT,
        altitude_m=fdm["position/h-sl-ft"] * FT,
        agl_m=fdm["position/h-agl-ft"] * FT,
        gamma_rad=fdm["flight-path/gamma-rad"],
        alpha_rad=fdm["aero/alpha-rad"],
        theta_rad=fdm["attitude/theta-rad"],
        q_radps=fdm["velocities/q-rad_sec"],
        elevator_pos_rad=fdm["fcs/elevator-pos-rad"],
        pitch_trim_norm=fdm["fcs/pitch-trim-cmd-norm"],
        throttles=tuple(fdm[f"fcs/throttle-cmd-norm[{i}]"] for i in range(n)),
    )
