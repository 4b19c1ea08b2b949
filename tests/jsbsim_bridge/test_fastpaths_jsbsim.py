"""The compiled JSBSim step gives the plain path's result bit for bit: a closed-loop trial flown as
campaigns fly it (the trial loop compiled end to end, JSBSim through its C++ entry points,
jsbsim_bridge.native) against the same loop run as plain Python on the step's Python source
(the property I/O through the jsbsim API, pre and post as py_func, the controller through its
dispatcher), on the 737 and on the 737 behind a sensor and actuator model and a gust (the
Disturbed wrapper: its cached step and loop, also against its generic closure compiled afresh).
And the native step's C++ pointers are checked before use and let go with the plant.

Run with ``python -m pytest -m jsbsim tests/jsbsim_bridge/test_fastpaths_jsbsim.py``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.jsbsim
pytest.importorskip("jsbsim")

from ailc.flying import trial  # noqa: E402
from ailc.flying.assembly import build_controller  # noqa: E402
from ailc.kernels import disturbed as disturbed_kernel  # noqa: E402
from ailc.kernels import loop as loop_kernel  # noqa: E402
from ailc.kernels.types import SplitStep  # noqa: E402
from ailc.plants import disturbances as dist  # noqa: E402
from ailc.plants.disturbed import Disturbed  # noqa: E402
from ailc.scenario.file import load_scenario  # noqa: E402
from jsbsim_bridge import JSBSimPlant, fastpaths, kernel, layout, native  # noqa: E402
from jsbsim_bridge.envelope import STATUS_FDM_STOPPED  # noqa: E402
from jsbsim_bridge.profile import load_profile  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
N = 600  # 5 s at 120 Hz


def _plain(step: SplitStep) -> SplitStep:
    """The same step on its Python source (numba's py_func of each compiled half)."""
    pre = getattr(step.pre, "py_func", step.pre)
    post = getattr(step.post, "py_func", step.post)
    return SplitStep(pre, step.io, post, step.readings0)


def _fly(plant, ctl, ref, s, plain: bool, generic: bool = False):
    """One trial: compiled (``generic``: on the Disturbed wrapper's generic closure around the native
    step, compiled afresh, instead of its cached specialisation), or as plain Python."""
    trace, telem = np.zeros((N, len(ctl.trace_labels))), np.zeros((N, len(plant.telemetry_labels)))
    ctl.begin_trial(1)
    kernel.NATIVE = not plain
    try:
        x = np.asarray(plant.reset(), dtype=float).copy()
        (ps, ph, pp), (cs, ch, cp) = plant.kernel(), ctl.kernel()  # (made at the first kernel() of a trial)
    finally:
        kernel.NATIVE = True
    assert isinstance(ps, SplitStep) == plain
    wrapped = isinstance(plant, Disturbed)
    if not plain:
        cached = fastpaths._fly_disturbed_ailc if wrapped else fastpaths._fly_ailc
        assert trial.sample_function(ps, cs)[3] is cached  # the cached loop
        if generic:
            ps = disturbed_kernel._generic(plant.inner.kernel().step)
            assert ps is not fastpaths.disturbed_native_step
            assert trial.sample_function(ps, cs)[3] is not cached
        done, code = trial.fly((ps, ph, pp), (cs, ch, cp), x, ref, s.dt, s.max_abs_u, trace, telem)
    else:
        split = _plain(plant.inner.kernel().step if wrapped else ps)
        split = disturbed_kernel._generic(split) if wrapped else split  # the composition in Python
        sample = trial._python_sample(split.pre, split.post, cs)
        done, code = loop_kernel.fly_trial.py_func(
            sample,
            split.io,
            ph,
            pp,
            ch,
            cp,
            split.readings0,
            x,
            ref[:, 0].tolist(),
            ref[:, 1].tolist(),
            s.dt,
            float(s.max_abs_u),
            trace,
            telem,
        )
    return done, code, trace, telem, ctl.state()


@pytest.mark.parametrize("wrapped", [False, True])
def test_compiled_jsbsim_step_is_the_python_step_bit_for_bit(wrapped):
    s = load_scenario(REPO / "scenarios" / "jsbsim_737.yaml")
    plant = JSBSimPlant(load_profile("737"), s.dt)
    try:
        if wrapped:
            block = {
                "sensor": {
                    "noise": [0.0002, 0.001, 0.0005],
                    "quantum": [1e-4, 1e-4, 1e-4],
                    "delay_samples": 1,
                    "seed": 3,
                },
                "actuator": {"delay_samples": 1, "lag_s": 0.05, "gain": 0.9},
                "gust": {"sigma_mps": 1.0, "seed": 4},
            }
            plant = Disturbed(
                plant, dist.from_config(dist.validate("d", block, "jsbsim", plant.disturbance_inputs)), N
            )
            plant.begin_trial(1)
        ctl = build_controller(s, plant.facts())
        ctl.set_state_bounds(s.max_abs_x)
        ref = s.reference.with_offset(float(plant.reset()[0])).sample(np.arange(N) * s.dt)[:, :2]
        start = ctl.state()
        fast = _fly(plant, ctl, ref, s, plain=False)
        ctl.load_state(start)
        slow = _fly(plant, ctl, ref, s, plain=True)
        others = [slow]
        if wrapped:
            ctl.load_state(start)
            others.append(_fly(plant, ctl, ref, s, plain=False, generic=True))
        for other in others:
            assert fast[:2] == other[:2] == (N, 0)
            for a, b in zip(fast[2:], other[2:]):
                assert np.array_equal(a, b)
        assert np.count_nonzero(fast[3][:, 3]) == N  # the throttle was written every sample
    finally:
        plant.close()


def test_an_envelope_exit_stops_the_fused_loop_at_the_same_sample():
    s = load_scenario(REPO / "scenarios" / "jsbsim_737.yaml")
    plant = JSBSimPlant(load_profile("737", {"envelope": {"alpha_max_rad": 0.06}}), s.dt)
    try:
        ctl = build_controller(s, plant.facts())
        ctl.set_state_bounds(s.max_abs_x)
        ref = 3.0 * s.reference.with_offset(float(plant.reset()[0])).sample(np.arange(N) * s.dt)[:, :2]
        start = ctl.state()
        fast = _fly(plant, ctl, ref, s, plain=False)
        ctl.load_state(start)
        slow = _fly(plant, ctl, ref, s, plain=True)
        assert fast[1] > 0 and fast[:2] == slow[:2], (fast[:2], slow[:2])
        assert np.array_equal(fast[2], slow[2]) and np.array_equal(fast[3], slow[3])
        assert plant.status_message(fast[1])
    finally:
        plant.close()


def test_the_737_flies_native_and_its_pointers_are_checked():
    plant = JSBSimPlant(load_profile("737"), 1 / 120)
    try:
        k = plant.kernel()
        assert k.step is kernel.step_native
        assert (
            trial.sample_function(
                k.step,
                build_controller(load_scenario(REPO / "scenarios" / "jsbsim_737.yaml"), plant.facts())
                .kernel()
                .step,
            )[3]
            is fastpaths._fly_ailc
        )
        h, io, gust = k.handle
        assert io[layout.I_FDM] == native.fdm_pointer(plant.fdm) != 0 and io[layout.I_GUST] == 0
        assert len(io) == layout.I_THROTTLE + 2  # one throttle per engine
        # a pointer of the wrong class, or none, is refused rather than used
        node = plant.fdm.get_property_manager().get_node("velocities/vt-fps")
        assert native.node_pointer(node) != 0
        assert native.node_pointer(plant.fdm) == native.fdm_pointer(node) == 0
        assert native.fdm_pointer(object()) == 0
        # the node pointer is the node: its value read natively equals the jsbsim API's
        assert _read(native.node_pointer(node)) == node.get_double_value()
    finally:
        plant.close()
    # a kernel flown after its plant is closed stops at once (its pointers are zeroed)
    assert not io.any()
    telem = np.zeros((1, len(plant.telemetry_labels)))
    assert k.step(k.handle, k.params, 0.0, 0, np.zeros(3), telem) == STATUS_FDM_STOPPED


def _read(pointer: int) -> float:
    import numba as nb

    @nb.njit
    def read(p):
        return native.get_double(p)

    return read(pointer)


def test_a_pointer_that_fails_its_check_gives_the_python_io_path(monkeypatch):
    plant = JSBSimPlant(load_profile("737"), 1 / 120)
    try:
        real = native.node_pointer
        monkeypatch.setattr(
            native, "node_pointer", lambda node: 0 if node.get_name() == "alpha-rad" else real(node)
        )
        plant.reset()
        assert isinstance(plant.kernel().step, SplitStep)
        monkeypatch.setattr(native, "node_pointer", real)
        plant.reset()
        assert plant.kernel().step is kernel.step_native
    finally:
        plant.close()
