"""Campaign-level learning, with bars derived from the measured behaviour (margins stated).

The numbers quoted were measured with the laws as the paper's proof needs them (and agree with
the hand implementation of tests/hand_ailc.py); the runs are deterministic, so a margin of a
few per cent only has to absorb harmless numerical changes (summation order, integrator
details), while each wrong law tried moved these results by more (see the test notes).
"""

import numpy as np
import pytest
import yaml
from conftest import REPO

from ailc.flying.campaign import run_campaign
from ailc.scenario.file import parse_scenario

A1, A3 = 0.74, 1.36  # section 4: a1 = Lbar_a, a3 = M_delta; P1 = 1/a1, P2 = 1/a3


def sign_scenario(small, p_sign):
    """The small scenario, short and stable under either P sign: zero initial weights (a gentle
    trial 1) and G8 = 0.01 (with the paper's 0.1 the printed sign diverges in trial 2)."""
    small["controller"].pop("initial")
    small["controller"].update(G8=0.01, p_law_sign=p_sign)
    small["trials"] = 3
    small["traces"] = {"keep": []}
    return parse_scenario(small)


@pytest.mark.parametrize("p_sign", ["lyapunov", "as_printed"])
def test_p_law_signs_are_told_apart_by_where_the_p_estimates_go(small, tmp_path, p_sign):
    """3 trials of 3 s, both signs stable. With the Lyapunov sign P1_hat and P2_hat rise every
    trial from 0.01 toward 1/a1 = 1.35 and 1/a3 = 0.74 (measured after trial 3: 0.0247 and
    0.329; bar +-10 %); as printed they fall every trial, away from them (measured -0.0048 and
    -1.09: both below their start, P2_hat below 0)."""
    res = run_campaign(sign_scenario(small, p_sign), tmp_path)
    assert res.success and res.trials_run == 3
    P1, P2 = np.r_[0.01, res.column("P1")], np.r_[0.01, res.column("P2")]
    if p_sign == "lyapunov":
        assert np.all(np.diff(P1) > 0) and np.all(np.diff(P2) > 0)
        assert P1[-1] == pytest.approx(0.0247, rel=0.10) and P2[-1] == pytest.approx(0.329, rel=0.10)
        assert P1[-1] < 1 / A1 and P2[-1] < 1 / A3
    else:
        assert np.all(np.diff(P1) < 0) and np.all(np.diff(P2) < 0)
        assert P1[-1] < 0.0 and P2[-1] < -0.5


def test_paper_tuned_learns_over_60_trials_and_p2_finds_1_over_m_delta(tmp_path):
    """scenarios/paper_tuned.yaml, its first 60 trials (T = 2 pi s at 1 kHz):

    - max|z1| falls in every trial from trial 2 on (measured: 0.0289 -> 0.02145 rad);
    - max|z1| of trial 60 <= 0.0221 rad (measured 0.02145, +3 %);
    - P2_hat within 5 % of 1/a3 = 1/M_delta (measured 0.754, +2.6 %);
    - max|u| of trial 60 within 10 % of the measured 644 rad (u settles where it did).
    """
    raw = yaml.safe_load((REPO / "scenarios" / "paper_tuned.yaml").read_text())
    raw.update(trials=60, traces={"keep": []})
    res = run_campaign(parse_scenario(raw), tmp_path)
    assert res.success and res.trials_run == 60
    z = res.column("max_abs_z1")
    assert np.all(np.diff(z[1:]) < 0)
    assert z[-1] <= 0.0221
    assert res.column("P2")[-1] == pytest.approx(1 / A3, rel=0.05)
    assert res.column("max_abs_u")[-1] == pytest.approx(644.2, rel=0.10)
