"""Margins on JSBSim: a delay search on a short 737 trial is deterministic and honest.
Run with ``python -m pytest -m jsbsim tests/commands/test_margins_jsbsim.py``."""

import json

import pytest
import yaml

pytestmark = pytest.mark.jsbsim
pytest.importorskip("jsbsim")

from conftest import REPO  # noqa: E402

from ailc.batch.runner import InlineRunner  # noqa: E402
from ailc.commands.margins.search import MarginSettings, run_margins  # noqa: E402
from ailc.scenario.file import parse_scenario  # noqa: E402


def test_jsbsim_margins_are_deterministic_and_bracketed():
    raw = yaml.safe_load((REPO / "scenarios" / "jsbsim_737.yaml").read_text())
    raw.update(trials=2, time={"T": 4.0, "dt": raw["time"]["dt"]}, traces={"keep": []})
    raw["controller"]["rbf"]["time"]["range"] = [0.0, 4.0]
    s = parse_scenario(raw, "x.yaml", REPO / "scenarios")
    settings = MarginSettings(max_delay_s=0.3, max_gain=8.0, gain_tol=0.05)
    a = run_margins(s, [2], InlineRunner(), settings)
    b = run_margins(s, [2], InlineRunner(), settings)
    assert json.dumps(a.to_json()) == json.dumps(b.to_json())
    t = a.trials[0]
    assert t.delay.fail_at is None or t.delay.fail_at == t.delay.pass_at + 1
    for br in (t.gain_up, t.gain_down):
        assert br.fail_at is None or abs(br.fail_at / br.pass_at - 1) <= 0.051
