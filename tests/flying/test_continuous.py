"""time.mode: continuous (ailc.flying.continuous): the closed loop as one ODE on the reduced model.

The fixed short configuration: the small scenario (tuned design) with T = 0.5 s and 2 trials, so
trial 2 also checks the carry-over of the estimates (Assumption 5). Measured on it (trial 2's
states every 1 ms and the estimates at its end, against the continuous loop at its default
tolerances):

    sampled dt   max|x error|   max|estimate error|
    1 ms         4.20           1.34
    0.1 ms       0.285          0.237
    0.01 ms      0.0275         0.0240       -> first order (slope 1.015 and 0.995 over the last decade)

The continuous result against itself: rtol 1e-8/atol 1e-10 (the default, LSODA) vs 1e-10/1e-12:
1.3e-6 in the states, 5.1e-7 in the estimates (bound asserted: 1e-5); vs BDF 4.4e-6 and 8.0e-7
(bound 2e-5); output grid 1 ms vs 0.1 ms: 1.6e-14 (bound 1e-10).
"""

import copy

import numpy as np
import pytest
from conftest import REPO, SMALL, same_result_files, write_yaml

from ailc.cli import main
from ailc.core.errors import ScenarioError
from ailc.flying import continuous
from ailc.flying.assembly import build_controller, build_plant
from ailc.flying.campaign import run_campaign
from ailc.kernels import continuous as continuous_kernel
from ailc.scenario.file import load_scenario, parse_scenario


@pytest.fixture
def short(small):
    small.update(trials=2, traces={"keep": []})
    small["time"]["T"] = 0.5
    return small


def _fly(cfg, **time_keys):
    d = copy.deepcopy(cfg)
    d["time"].update(time_keys)
    return run_campaign(parse_scenario(d))


def _trial2(result, stride=1):
    """Trial 2's measured state every ``stride`` samples, and the estimates at its end."""
    return result.traces[2].data[::stride, 1:4], result.state


@pytest.fixture(scope="module")
def reference_run():
    d = copy.deepcopy(SMALL)
    d.update(trials=2, traces={"keep": []})
    d["time"].update(T=0.5, dt=1e-3, mode="continuous")
    return run_campaign(parse_scenario(d))


def test_first_derivatives_at_t0_are_the_sampled_kernels(short):
    """At t = 0 the ODE's estimate rates are the sampled kernel's first Euler increment / dt,
    and u is its first u: the same laws are called, wired the same way."""
    s = parse_scenario(short)
    plant = build_plant(s, None)
    ctl = build_controller(s, plant.facts())
    ctl.begin_trial(1)
    x0 = plant.reset()
    ref = s.reference.sample(np.array([0.0]))[0]
    est0 = ctl.estimates()
    work, lay = ctl.records_copy()
    row = np.zeros(13)
    u = ctl.step(x0, 0.0, ref[0], ref[1], row)
    y = np.concatenate([x0, est0, [row[9], row[10]]]).reshape(-1, 1)
    dy, sig = np.empty_like(y), np.empty((1, 13))
    continuous_kernel.closed_loop(
        0.0,
        y,
        ref[0],
        ref[1],
        work,
        lay,
        plant.params.packed(),
        continuous.uncertainty_table(plant.uncertainty),
        dy,
        sig,
    )
    assert sig[0, 8] == pytest.approx(u, rel=1e-14)
    np.testing.assert_allclose(sig[0, 5:13], row[5:13], rtol=1e-13, atol=1e-13)
    rate, increment = dy[3 : 3 + est0.size, 0], (ctl.estimates() - est0) / s.dt
    s3 = 3 * 9 + 2  # S3_hat: the sampled step hits S_max = 1 in one step (rate 1.4e6)
    assert ctl.estimates()[s3] == 1.0 and rate[s3] * s.dt > 1.0
    keep = np.arange(est0.size) != s3
    np.testing.assert_allclose(rate[keep], increment[keep], rtol=1e-9, atol=1e-9)
    assert dy[-2, 0] == dy[-1, 0] == 0.0  # the filters start at alpha(0)


def test_sampled_mode_converges_to_the_continuous_one_at_first_order(short, reference_run):
    cx, cs = _trial2(reference_run)
    errs = []
    for dt in (1e-3, 1e-4, 1e-5):
        sx, ss = _trial2(_fly(short, dt=dt), int(round(1e-3 / dt)))
        errs.append((np.max(np.abs(sx - cx)), np.max(np.abs(ss - cs))))
    errs = np.array(errs)
    assert np.all(np.diff(errs, axis=0) < 0)
    order = np.log10(errs[1] / errs[2])  # over the last decade, 0.1 ms -> 0.01 ms
    assert np.all((0.9 < order) & (order < 1.1)), (errs, order)
    assert errs[2, 0] < 0.035 and errs[2, 1] < 0.03


def test_continuous_result_does_not_depend_on_tolerance_method_or_grid(short, reference_run):
    cx, cs = _trial2(reference_run)
    for keys, bound in (
        ({"solver": {"rtol": 1e-10, "atol": 1e-12}}, 1e-5),
        ({"solver": {"method": "BDF"}}, 2e-5),
        ({"dt": 1e-4}, 1e-10),
    ):
        r = _fly(short, mode="continuous", **{"dt": 1e-3, **keys})
        x, e = _trial2(r, 10 if keys.get("dt") == 1e-4 else 1)
        assert np.max(np.abs(x - cx)) < bound and np.max(np.abs(e - cs)) < bound, keys


def test_same_scenario_twice_is_bit_identical_and_resumes_identically(short, chdir_tmp, tmp_path):
    short["time"]["mode"] = "continuous"
    short["trials"] = 3
    f = write_yaml(chdir_tmp / "s.yaml", short)
    assert main(["run", str(f), "--out", "a", "--quiet"]) == 0
    assert main(["run", str(f), "--out", "b", "--quiet"]) == 0
    same_result_files(chdir_tmp / "a", chdir_tmp / "b")
    s = load_scenario(f)

    def boom(k, K, row):
        if k == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_campaign(s, chdir_tmp / "cut", progress=boom)
    run_campaign(s, chdir_tmp / "cut", resume=True).save(chdir_tmp / "cut")
    run_campaign(s, chdir_tmp / "ref").save(chdir_tmp / "ref")
    same_result_files(chdir_tmp / "ref", chdir_tmp / "cut")


def test_a_crossed_bound_stops_the_trial_at_the_crossing(short):
    short["divergence"] = {"max_abs_u": 2000.0}
    cont = _fly(short, mode="continuous")
    samp = _fly(short)
    assert cont.status == samp.status == "diverged"
    row, last = cont.rows[-1], cont.traces[1].data[-1]
    assert row["trial"] == 1
    assert row["reason"].startswith("|u| = 2000 rad reached the divergence bound 2000 rad")
    assert "continuous time" in row["reason"]
    assert abs(last[8]) == pytest.approx(2000.0, rel=1e-6)
    assert abs(row["stop_time"] - samp.rows[-1]["stop_time"]) < 0.002  # the sampled loop's sample
    short["divergence"] = {"max_abs_u": 100.0}  # |u(0)| = 1553: at once
    at_once = _fly(short, mode="continuous")
    assert at_once.rows[-1]["samples"] == 1 and at_once.rows[-1]["stop_time"] == 0.0


def test_an_integrator_failure_is_reported_as_one(short, monkeypatch):
    monkeypatch.setattr(continuous, "MAX_EVALS_PER_SAMPLE", 0.02)
    r = _fly(short, mode="continuous")
    assert r.status == "diverged"
    reason = r.rows[-1]["reason"]
    assert reason.startswith("the integrator failed near t = ") and "the step size collapsed" in reason
    assert "LSODA, rtol 1e-08, atol 1e-10" in reason


BAD = [
    ("mode", "continous", "time.mode: must be one of sampled, continuous; got 'continous'"),
    ("mode", 3, "time.mode: must be one of sampled, continuous; got 3"),
    ("mode", None, "time.mode: must be one of sampled, continuous; got None"),
    ("solver", {"method": "RK45"}, "time.solver.method: must be one of Radau, BDF, LSODA; got 'RK45'"),
    ("solver", {"rtol": 1e-6}, "time.solver: is read only with time.mode: continuous"),
]


@pytest.mark.parametrize("key,value,message", BAD, ids=[f"{b[0]}={b[1]!r}" for b in BAD])
def test_bad_time_mode_is_a_one_line_error(small, chdir_tmp, capsys, key, value, message):
    small["time"][key] = value
    if key == "solver" and "method" in value:
        small["time"]["mode"] = "continuous"
    f = write_yaml(chdir_tmp / "bad.yaml", small)
    assert main(["validate", str(f)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"{f}: {message}"), err


@pytest.mark.parametrize(
    "change,message",
    [
        (
            {"controller.derivative.method": "difference"},
            "continuous needs controller.derivative.method: filter",
        ),
        ({"disturbances": {"sensor": {"noise": 0.001, "seed": 1}}}, "continuous flies no sensor disturbance"),
    ],
)
def test_what_the_continuous_mode_cannot_fly_is_a_one_line_error(small, change, message):
    s = parse_scenario(small)
    with pytest.raises(ScenarioError, match=f"time.mode: {message}"):
        s.with_overrides({"time.mode": "continuous", **change})


def test_jsbsim_with_the_continuous_mode_is_a_one_line_error():
    s = load_scenario(REPO / "scenarios" / "jsbsim_737.yaml")
    with pytest.raises(ScenarioError) as err:
        s.with_overrides({"time.mode": "continuous"})
    text = str(err.value)
    assert "\n" not in text
    assert text.endswith(
        "time.mode: continuous needs plant.type reduced, got jsbsim (JSBSim is a "
        "discrete-time simulator: fly it sampled)"
    ), text
