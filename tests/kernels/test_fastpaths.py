"""Each fast path gives the plain path's result: the Gaussian recurrence against the direct
Gaussians (to ailc.controllers.rbf.RECURRENCE_TOL), the cached compiled trial loop against the same loop
compiled afresh and run as plain Python (bit for bit), and so for the reduced model behind a
sensor and actuator model (the Disturbed wrapper's cached step and loop against its generic
closure compiled afresh and its plain Python composition)."""

import math
from pathlib import Path

import numpy as np
import pytest

from ailc.controllers.rbf import RECURRENCE_TOL, diagonal_centres, even_spacing, gaussian_basis
from ailc.core.fileio import read_yaml
from ailc.flying import trial
from ailc.flying.assembly import build_controller, build_plant
from ailc.kernels import disturbed as disturbed_kernel
from ailc.kernels import fastpaths, jit
from ailc.kernels import loop as loop_kernel
from ailc.kernels.reduced import reduced_step
from ailc.scenario.file import load_scenario, parse_scenario

REPO = Path(__file__).resolve().parents[2]


def _both(z, centres, widths):
    return gaussian_basis(z, centres, widths), gaussian_basis(z, centres, widths, recurrence=False)


@pytest.mark.parametrize("nodes", [3, 9, 63, 250])
def test_recurrence_matches_direct_gaussians_far_and_near(nodes):
    rng = np.random.default_rng(nodes)
    T = 6.283185307179586
    c = diagonal_centres(nodes, [(-1.0, 1.0), (0.0, T)])
    assert even_spacing(c, [1.0, 1.0]) is not None
    for widths in ([5.3, T / (nodes - 1)], [0.04, T / (nodes - 1)], [0.3, 0.05 * T / (nodes - 1)]):
        for z in [*rng.uniform([-3.0, -T], [3.0, 2 * T], size=(300, 2)), [50.0, 40 * T], [-1e3, 0.0]]:
            fast, plain = _both(z, c, widths)
            assert np.max(np.abs(fast - plain)) <= RECURRENCE_TOL, (z, widths)


def test_recurrence_underflows_gracefully_far_from_every_centre():
    # the nearest centre is 249 widths from the first: a recurrence from node 0 would start at
    # exp(-31000) = 0 and give 0 everywhere; started at the nearest node it keeps the peak
    c = diagonal_centres(250, [(0.0, 249.0)])
    fast, plain = _both([249.0], c, [1.0])
    assert fast[-1] == 1.0 and plain[-1] == 1.0
    assert np.max(np.abs(fast - plain)) <= RECURRENCE_TOL
    fast, plain = _both([1e6], c, [1.0])  # beyond every centre: all underflow
    assert np.all(fast == 0.0) and np.all(plain == 0.0)


def test_recurrence_keeps_nan_and_one_input():
    c = diagonal_centres(9, [(-1.0, 1.0)])
    fast, plain = _both([float("nan")], c, [5.3])
    assert np.all(np.isnan(fast)) and np.all(np.isnan(plain))
    fast, plain = _both([0.3], c, [0.2])
    assert np.max(np.abs(fast - plain)) <= RECURRENCE_TOL and math.isclose(np.sum(fast), np.sum(plain))


def test_uneven_or_few_centres_fall_back_to_the_direct_form_bit_for_bit():
    uneven = np.array([[-1.0], [-0.2], [0.1], [1.0]])
    assert even_spacing(uneven, [1.0]) is None
    assert even_spacing(diagonal_centres(2, [(-1.0, 1.0)]), [1.0]) is None
    assert even_spacing(np.zeros((5, 1)), [1.0]) is None  # all coincide
    skew = diagonal_centres(5, [(-1.0, 1.0)]).copy()
    skew[2, 0] += 1e-9
    assert even_spacing(skew, [1.0]) is None
    for centres in (uneven, skew):
        fast, plain = _both([0.37], centres, [0.5])
        assert np.array_equal(fast, plain)


#: a sensor and actuator model the sampled paper_tuned design still flies through
DISTURBED = {
    "sensor": {"noise": [1e-6, 2e-6, 2e-6], "quantum": [1e-6, 1e-6, 1e-6], "delay_samples": 0, "seed": 5},
    "actuator": {"delay_samples": 1, "lag_s": 0.0005, "gain": 0.98},
}


def _paper_tuned(nodes_direct=False, disturbances=None):
    path = REPO / "scenarios" / "paper_tuned.yaml"
    if disturbances is None:
        s = load_scenario(path)
    else:
        raw = {**read_yaml(path, "scenario"), "disturbances": disturbances}
        s = parse_scenario(raw, str(path), path.parent)
    plant = build_plant(s, None)
    ctl = build_controller(s, plant.facts())
    if nodes_direct:
        ctl.records[1].net["even"] = 0  # every network's Gaussians directly
    N = s.n_samples
    ref = np.ascontiguousarray(s.reference.sample(np.arange(N) * s.dt)[:, :2])
    return s, plant, ctl, ref


def _fly(s, plant, ctl, ref, how="campaign", step=None):
    """One trial: as a campaign flies it (:class:`ailc.flying.trial.SampledTrial`), or the same loop
    compiled afresh, or as plain Python (on the plant step ``step`` instead of the plant
    kernel's, if given)."""
    N = len(ref)
    trace, telem = np.zeros((N, len(ctl.trace_labels))), np.zeros((N, len(plant.telemetry_labels)))
    ctl.begin_trial(1)
    if how == "campaign":
        done, code, _, _ = trial.SampledTrial()(plant, ctl, ref, s.max_abs_u, s.max_abs_x, trace, telem)
    else:
        x = np.asarray(plant.reset(), dtype=float).copy()
        (ps, ph, pp), (cs, ch, cp) = plant.kernel(), ctl.kernel()
        ps = ps if step is None else step
        ctl.set_state_bounds(s.max_abs_x)
        if how == "fresh":
            sample, io, loop = (
                trial._compiled_sample(ps, loop_kernel.no_post, cs),
                loop_kernel.no_io,
                loop_kernel.fly_trial,
            )
            yr, yrd = ref[:, 0].copy(), ref[:, 1].copy()
        else:
            sample, io = trial._python_sample(ps, loop_kernel.no_post.py_func, cs), loop_kernel.no_io.py_func
            loop, yr, yrd = loop_kernel.fly_trial.py_func, ref[:, 0].tolist(), ref[:, 1].tolist()
        done, code = loop(
            sample, io, ph, pp, ch, cp, (0.0,), x, yr, yrd, s.dt, float(s.max_abs_u), trace, telem
        )
    return int(done), int(code), trace, ctl.state()


def _assert_same_flights(out: dict, n: int) -> None:
    """The first flight of ``out`` ({how: _fly's result}) flew all ``n`` samples, and every other
    gives its samples, trace and controller state bit for bit."""
    (_, a), *others = out.items()
    assert a[:2] == (n, 0)
    for how, b in others:
        assert a[:2] == b[:2] and np.array_equal(a[2], b[2]) and np.array_equal(a[3], b[3]), how


def test_cached_loop_is_the_plain_loop_bit_for_bit():
    s, plant, ctl, ref = _paper_tuned()
    ref = ref[:1500]
    start = ctl.state()
    out = {}
    for how in ("campaign", "fresh", "python"):
        ctl.load_state(start)
        out[how] = _fly(s, plant, ctl, ref, how)
    assert trial.sample_function(plant.kernel().step, ctl.kernel().step)[3] is fastpaths._fly_reduced_ailc
    _assert_same_flights(out, 1500)


def test_disturbed_reduced_model_flies_its_cached_loop_as_the_generic_and_plain_steps_bit_for_bit():
    s, plant, ctl, ref = _paper_tuned(disturbances=DISTURBED)
    plant.begin_trial(1)
    step = plant.kernel().step
    assert step is fastpaths.disturbed_reduced_step  # the cached specialisation
    assert trial.sample_function(step, ctl.kernel().step)[3] is fastpaths._fly_disturbed_reduced_ailc
    generic = disturbed_kernel._generic(reduced_step)  # the closure, compiled afresh
    python = disturbed_kernel._generic(reduced_step.py_func)  # the composition as plain Python
    assert generic is not step and not hasattr(python, "py_func")
    ref = ref[:600]
    start = ctl.state()
    out = {}
    for how, st in (("campaign", None), ("fresh", generic), ("python", python)):
        ctl.load_state(start)
        out[how] = _fly(s, plant, ctl, ref, "python" if st is python else how, step=st)
    _assert_same_flights(out, 600)


def test_controller_with_the_recurrence_flies_the_direct_trial_to_rounding():
    s, plant, ctl, ref = _paper_tuned()
    fast = _fly(s, plant, ctl, ref)
    s, plant, ctl, ref = _paper_tuned(nodes_direct=True)
    plain = _fly(s, plant, ctl, ref)
    assert fast[:2] == plain[:2] == (len(ref), 0)
    assert not np.array_equal(fast[2], plain[2])  # the two paths did differ
    scale = np.maximum(1.0, np.abs(plain[2]))
    assert np.max(np.abs(fast[2] - plain[2]) / scale) <= 1e-9
    assert np.max(np.abs(fast[3] - plain[3]) / np.maximum(1.0, np.abs(plain[3]))) <= 1e-12


def test_the_cache_guard_finds_every_file_a_kernel_compiles_in():
    """The guard's sources of the cached reduced-model loop: the loop's own file, the template, the
    kernels it inlines, the modules whose functions they call and those whose constants they read."""
    names = {Path(f).name for f in jit.sources(fastpaths._fly_reduced_ailc)}
    assert {
        "fastpaths.py",
        "loop.py",
        "ailc.py",
        "laws.py",
        "rbf.py",
        "controller.py",
        "reduced.py",
        "types.py",
    } <= names, names
    assert "disturbed.py" not in {Path(f).name for f in jit.sources(reduced_step)}
    # numba keeps its cache index where the guard looks (else the guard switches caching off)
    assert jit._index_path(reduced_step) is not None
