"""Margins: on a (nearly) linear reduced plant with a fixed-gain LQR, the measured delay and
gain margins agree with the sampled loop's analytic ones; the brackets are honest; reruns
are identical."""

import copy
import json

import numpy as np
import pytest
import scipy.optimize

from ailc.batch.runner import InlineRunner
from ailc.commands.margins.report import write_margins_report
from ailc.commands.margins.search import (
    MarginSettings,
    default_trials,
    fly_perturbed,
    linear_radius,
    run_margins,
)
from ailc.controllers.base import LinearFeedback
from ailc.controllers.linear_design import Weights, design_lqr
from ailc.flying.assembly import build_plant
from ailc.plants.facts import ModelParams
from ailc.scenario.file import parse_scenario

# The reduced model made linear: no constant terms, g/V_T negligible, no uncertainty.
PARAMS = {"Lbar_a": 0.74, "Lbar_0": 0.0, "M_alpha": -2.0, "M_q": -0.5, "M_delta": 1.36, "VT": 1e7, "g": 9.8}
DT = 0.01


def _linear_scenario():
    return parse_scenario(
        {
            "name": "linear",
            "plant": {"type": "reduced", "params": PARAMS},
            "reference": {"amplitude": 0.01, "omega": 1.0, "ramp_tau": 0.5},
            "time": {"T": 20.0, "dt": DT},
            "controller": {"type": "lqr", "model": PARAMS, "weights": {"gamma": 1e4, "integral": 1e3}},
            "trials": 1,
            "divergence": {"max_abs_u": 5.0, "max_abs_state": [0.5, 0.5, 5.0]},
        }
    )


def _closed_loop(design, g: float, d: int) -> np.ndarray:
    """The sampled loop with the LQR (and its integrator), a gain g on the applied u and d
    samples of input delay (a shift register of past commands)."""
    Aa = np.block([[design.Ad, np.zeros((3, 1))], [DT * design.C, np.ones((1, 1))]])
    Ba = np.vstack([design.Bd, np.zeros((1, 1))])
    K = design.K
    if d == 0:
        return Aa - g * Ba @ K
    n = 4 + d
    M = np.zeros((n, n))
    M[:4, :4] = Aa
    M[:4, n - 1] = g * Ba[:, 0]  # the plant gets the oldest command
    M[4, :4] = -K[0]  # the newest command
    for i in range(1, d):
        M[4 + i, 4 + i - 1] = 1.0
    return M


def _rho(design, g, d):
    return float(np.max(np.abs(np.linalg.eigvals(_closed_loop(design, g, d)))))


def test_measured_margins_agree_with_the_sampled_loops_analytic_ones():
    s = _linear_scenario()
    design = design_lqr(ModelParams(**{**PARAMS, "M_0": 0.0}), DT, Weights(gamma=1e4, integral=1e3), True)
    assert _rho(design, 1.0, 0) < 1.0
    d_crit = next(d for d in range(1, 200) if _rho(design, 1.0, d) >= 1.0)
    g_up = scipy.optimize.brentq(lambda g: _rho(design, g, 0) - 1.0, 1.0, 100.0, xtol=1e-10)
    settings = MarginSettings(error_ratio=1e6, max_delay_s=1.0, max_gain=100.0, gain_tol=0.002)
    m = run_margins(s, [1], InlineRunner(), settings).trials[0]
    # an unstable loop must blow up within the 20 s trial to count, so the measured margin may
    # sit just beyond the analytic one, never inside it
    assert m.delay.fail_at in (d_crit, d_crit + 1), (m.delay, d_crit)
    assert g_up <= m.gain_up.fail_at <= 1.03 * g_up, (m.gain_up, g_up)
    lower = [g for g in np.geomspace(0.999, 0.01, 400) if _rho(design, g, 0) >= 1.0]
    if lower:
        g_down = scipy.optimize.brentq(lambda g: _rho(design, g, 0) - 1.0, lower[0], 1.0, xtol=1e-10)
        assert g_down / 1.03 <= m.gain_down.fail_at <= g_down, (m.gain_down, g_down)
    else:
        assert m.gain_down.fail_at is None or m.gain_down.fail_at < 0.02


def test_the_linearised_loop_is_the_tests_own_and_a_stated_margin_is_checked_on_it(tmp_path):
    """An unstable airframe (M_alpha > 0) under the LQR: below g = 0.197 the loop is unstable, but
    so slowly that a 4 s trial stays inside its bounds down to g = 0.01; the check at the stated
    margin finds it and the margin stated is the linearised loop's."""
    params = {**PARAMS, "M_alpha": 1.0}
    model = ModelParams(**{**params, "M_0": 0.0})
    design = design_lqr(model, DT, Weights(gamma=1e4, integral=1e3), True)
    fb = LinearFeedback(design.K[0], True)
    for g, d in ((1.0, 0), (0.3, 0), (2.0, 3), (1.0, 7)):
        assert linear_radius(model, fb, DT, d, g) == pytest.approx(_rho(design, g, d), rel=1e-12)
    g_down = scipy.optimize.brentq(lambda g: _rho(design, g, 0) - 1.0, 0.1, 0.999, xtol=1e-10)
    s = parse_scenario(
        {
            "name": "unstable_airframe",
            "plant": {"type": "reduced", "params": params},
            "reference": {"amplitude": 0.01, "omega": 1.0, "ramp_tau": 0.5},
            "time": {"T": 4.0, "dt": DT},
            "controller": {"type": "lqr", "model": params, "weights": {"gamma": 1e4, "integral": 1e3}},
            "trials": 1,
            "divergence": {"max_abs_u": 5.0, "max_abs_state": [0.5, 0.5, 5.0]},
        }
    )
    m = run_margins(s, [1], InlineRunner(), MarginSettings(error_ratio=1e6, gain_tol=0.002))
    t = m.trials[0]
    assert t.gain_down.fail_at is None and t.gain_down.pass_at < 0.02  # flown: no failure
    c = t.checks["gain_down"]
    assert c.method == "linearised closed loop" and c.stable is False
    assert g_down / 1.003 <= t.margin("gain_down") <= g_down
    words = " ".join(write_margins_report([m], tmp_path, "s.yaml"))
    assert f"({20 * np.log10(t.margin('gain_down')):+.3g} dB) (the linearised closed loop" in words
    assert "passes 1e+06 x the nominal" in words and "the margins above are the check's" in words


def _small_tuned(small):
    raw = copy.deepcopy(small)
    raw.update(trials=4, time={"T": 1.0, "dt": 0.001}, traces={"keep": []})
    return parse_scenario(raw)


def test_brackets_are_honest_and_reruns_identical(small, tmp_path):
    s = _small_tuned(small)
    settings = MarginSettings(error_ratio=2.0, max_delay_s=0.05, max_gain=20.0, gain_tol=0.05)
    a = run_margins(s, [1, 4], InlineRunner(), settings)
    b = run_margins(s, [1, 4], InlineRunner(), settings)
    assert json.dumps(a.to_json()) == json.dumps(b.to_json())
    rows = {r["trial"]: r for r in a.nominal_rows}
    inner = build_plant(s, None, disturbed=False)
    from ailc.commands.margins.search import nominal_states

    _, states = nominal_states(s, [1, 4])
    for t in a.trials:
        limit = 2.0 * rows[t.trial]["max_abs_z1"]

        def fails(delay=0, gain=1.0):
            r = fly_perturbed(s, inner, t.trial, states[t.trial], delay, gain)
            return bool(r["diverged"]) or not r["max_abs_z1"] <= limit

        assert not fails()  # the nominal trial passes
        if t.delay.fail_at is not None:
            assert fails(delay=int(t.delay.fail_at)) and not fails(delay=int(t.delay.pass_at))
            assert t.delay.fail_at - t.delay.pass_at == 1
        for b_ in (t.gain_up, t.gain_down):
            if b_.fail_at is not None:
                assert fails(gain=b_.fail_at) and not fails(gain=b_.pass_at)
                assert abs(np.log(b_.fail_at / b_.pass_at)) <= np.log1p(0.05) + 1e-12
    inner.close()
    for t in a.trials:  # the AILC is not linear: each stated margin checked by a longer flight
        assert {c.method for c in t.checks.values()} == {"flight 3 x T long"}, t.checks
    verdict = write_margins_report([a], tmp_path, "s.yaml")
    assert (tmp_path / "margins.md").is_file() and (tmp_path / "margins.png").is_file() and verdict
    assert json.loads((tmp_path / "margins.json").read_text())["kind"] == "margins"


def test_default_trials_are_spread_over_the_campaign():
    assert default_trials(400) == [1, 100, 200, 300, 400]
    assert default_trials(3) == [1, 2, 3]
    assert default_trials(1) == [1]


def test_a_trial_outside_the_campaign_is_a_one_line_error(small):
    from ailc.core.errors import AILCError

    with pytest.raises(AILCError, match=r"--trials: \[9\] outside"):
        run_margins(_small_tuned(small), [1, 9], InlineRunner())


def test_ailc_margins_writes_its_folder_whole(small, tmp_path, chdir_tmp, capsys):
    from conftest import write_yaml

    from ailc.cli import main

    raw = copy.deepcopy(small)
    raw.update(trials=2, time={"T": 0.5, "dt": 0.001}, traces={"keep": []})
    f = write_yaml(tmp_path / "s.yaml", raw)
    assert main(["margins", str(f), "--out", "m", "--at", "1,2", "--workers", "1", "--quiet"]) == 0
    first = json.loads((tmp_path / "m" / "margins.json").read_text())
    assert [t["trial"] for t in first["results"][0]["trials"]] == [1, 2]
    assert main(["margins", str(f), "--out", "m", "--at", "2", "--workers", "1", "--quiet"]) == 0
    again = json.loads((tmp_path / "m" / "margins.json").read_text())
    assert [t["trial"] for t in again["results"][0]["trials"]] == [2]  # replaced whole
    assert sorted(p.name for p in tmp_path.iterdir() if p.name.startswith(".m")) == []  # no leftovers
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("keep me")
    assert main(["margins", str(f), "--out", "mine", "--quiet"]) == 2
    assert "not an ailc folder" in capsys.readouterr().err
    assert main(["margins", str(f), "--at", "1,x", "--quiet"]) == 2


def test_pid_flown_upper_gain_margin_is_its_designs_stated_one():
    """The pid baseline on the linear plant: the gain on u at which the flown loop diverges is the
    design's own gain_margin_up (the sampled loop's spectral radius crosses 1), within the search's
    tolerance: its linear_feedback is the law it flies and its stated margin is not assumed."""
    from ailc.controllers.pid import PIDConfig, design_pid

    s = parse_scenario(
        {
            "name": "linear_pid",
            "plant": {"type": "reduced", "params": PARAMS},
            "reference": {"amplitude": 0.01, "omega": 1.0, "ramp_tau": 0.5},
            "time": {"T": 10.0, "dt": DT},
            "controller": {"type": "pid", "model": PARAMS},
            "trials": 1,
            "divergence": {"max_abs_u": 5.0, "max_abs_state": [0.5, 0.5, 5.0]},
        }
    )
    g_up = design_pid(PIDConfig(model=ModelParams(**{**PARAMS, "M_0": 0.0})), DT).gain_margin_up
    assert g_up is not None and 1.5 < g_up < 300.0
    settings = MarginSettings(error_ratio=1e6, max_delay_s=0.05, max_gain=300.0, gain_tol=0.002)
    m = run_margins(s, [1], InlineRunner(), settings).trials[0]
    assert g_up <= m.gain_up.fail_at <= 1.03 * g_up, (m.gain_up, g_up)


# --- ailc.margins: the command as a function ----------------------------------------------------


def _tiny_lqr(folder):
    """A tiny linear scenario under a fixed-gain LQR (its margins are checked on the linearised
    loop, no longer flight), 2 trials of 2 s, as a file."""
    from conftest import write_yaml

    raw = copy.deepcopy(_linear_scenario().raw)  # (a Scenario is read-only: one's own copy)
    raw.update(name="tiny_lqr", trials=2, time={"T": 2.0, "dt": DT})
    folder.mkdir()
    return write_yaml(folder / "tiny_lqr.yaml", raw)


def _without_provenance(path):
    d = json.loads(path.read_text())
    del d["provenance"]
    return d


def _document(path):
    return [line for line in path.read_text().splitlines() if not line.startswith("Made with ailc")]


def test_margins_in_memory_writes_nothing_and_saves_the_commands_folder(tmp_path, monkeypatch):
    import ailc
    from ailc.cli import main

    f = _tiny_lqr(tmp_path / "in")
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    r = ailc.margins(f, at=[1, 2], workers=1)
    assert list(work.iterdir()) == [] and r.folder is None and r.paths == {}
    assert r.at == (1, 2) and [t.trial for t in r.own.trials] == [1, 2] and r.own.controller_kind == "lqr"
    assert r.skipped == () and r.exit_code == 0 and r.headline == r.verdict[-1] and "in memory" in repr(r)
    df = r.to_pandas()
    assert list(df.columns) == ["controller", "trial", "delay_margin_s", "gain_down_db", "gain_up_db"]
    assert df["trial"].tolist() == [1, 2] and df["controller"].tolist() == ["lqr", "lqr"]
    assert df["delay_margin_s"].tolist() == [t.delay_margin_s(DT) for t in r.own.trials]
    from matplotlib.figure import Figure

    figures = r.plot()
    assert len(figures) == 1 and isinstance(figures[0], Figure)
    assert list(work.iterdir()) == []  # still nothing written

    # the command (the function into its default folder, ailc.AUTO) and the result saved from memory
    assert main(["margins", str(f), "--at", "1,2", "--workers", "1", "--quiet"]) == 0
    cli = work / "runs" / "margins_tiny_lqr"
    saved = r.save(work / "saved")
    assert saved.folder == work / "saved" and saved.paths["document"] == work / "saved" / "margins.md"
    assert sorted(p.name for p in saved.folder.iterdir()) == sorted(p.name for p in cli.iterdir())
    assert _without_provenance(saved.folder / "margins.json") == _without_provenance(cli / "margins.json")
    assert _document(saved.folder / "margins.md") == _document(cli / "margins.md")
    for name in ("margins.png", "run.json"):
        assert (saved.folder / name).read_bytes() == (cli / name).read_bytes(), name
    summary = r.summary()
    del summary["provenance"]
    assert summary == _without_provenance(cli / "margins.json")
    assert saved.summary() == json.loads((work / "saved" / "margins.json").read_text())


def test_margins_bad_input_is_the_commands_one_line_message_and_nothing_is_written(
    tmp_path, monkeypatch, capsys
):
    import ailc
    from ailc.cli import main
    from ailc.core.errors import AILCError

    f = _tiny_lqr(tmp_path / "in")
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    for kw, argv in (
        ({"at": [1, 5]}, ["--at", "1,5"]),
        ({"at": "1:x:1"}, ["--at", "1:x:1"]),
        ({"trials": "1,2"}, ["--trials", "1,2"]),
        ({"error_ratio": "1"}, ["--error-ratio", "1"]),
        ({"workers": 0}, ["--workers", "0"]),
        ({"out": " "}, ["--out", " "]),
    ):
        with pytest.raises(AILCError) as info:
            ailc.margins(f, **kw)
        assert main(["margins", str(f), *argv, "--quiet"]) == 2
        assert capsys.readouterr().err == f"{info.value}\n" and "\n" not in str(info.value), kw
    assert "--at: 5 is outside [1, 2]" in str(
        pytest.raises(AILCError, ailc.margins, f, at=[5]).value
    )  # the function's list is read as the command's text
    with pytest.raises(AILCError, match=r"^--trials: must be >= 1, got 0$"):
        ailc.margins(f, trials=0)
    with pytest.raises(AILCError, match=r"^--error-ratio: must be > 1, got 0.5$"):
        ailc.margins(f, error_ratio=0.5)
    assert list(work.iterdir()) == []
