"""Issue 13 on JSBSim: what only a built, trimmed FDM shows (items 2 and 4; validate trims;
keys named rightly; a Ctrl-C landing in JSBSim's logger callback)."""

from __future__ import annotations

import copy
import os
import signal
import subprocess
import sys
import time

import pytest
import yaml
from conftest import REPO, write_yaml
from support import interrupted_run, one_line_error, snapshot

from ailc.cli import main
from ailc.core.interrupt import CALLBACKS

pytestmark = [pytest.mark.jsbsim, pytest.mark.usefixtures("no_figures")]


@pytest.fixture(autouse=True)
def no_figures(monkeypatch):
    monkeypatch.setattr("ailc.reports.run.write_figures", lambda run_dir, figures: {})


@pytest.fixture
def jet(chdir_tmp):
    """The shipped 737 scenario cut to 2 s trials, flying a copy of the 737 profile (./737.yaml)."""
    s = yaml.safe_load((REPO / "scenarios" / "jsbsim_737.yaml").read_text())
    s["time"]["T"], s["trials"] = 2.0, 3
    s.pop("output", None)
    (chdir_tmp / "737.yaml").write_text((REPO / "aircraft" / "737.yaml").read_text())
    s["plant"]["aircraft"] = "./737.yaml"
    return s


UNTRIMMABLE = {"flight_condition": {"altitude_ft": 99000}}
NO_PROPERTY = {"properties": {"fcs/no-such-property": 1.0}}


@pytest.mark.parametrize(
    "overrides, expect",
    [
        (UNTRIMMABLE, "JSBSim could not trim the 737"),
        (
            NO_PROPERTY,
            "plant.overrides.properties.fcs/no-such-property: JSBSim model '737' has no such property",
        ),
        (
            {"model": "c172x"},
            "plant.overrides.model: the profile's elevator mapping does not match JSBSim model",
        ),
    ],
    ids=["untrimmable", "unknown-property", "overrides.model"],
)
def test_2_validate_and_run_refuse_what_only_the_fdm_shows_and_the_old_run_stays(
    jet, chdir_tmp, capsys, overrides, expect
):
    f = write_yaml(chdir_tmp / "s.yaml", {**jet, "trials": 1})
    assert main(["run", str(f), "--out", "D", "--quiet"]) == 0
    before = snapshot(chdir_tmp / "D")
    bad = copy.deepcopy(jet)
    bad["plant"]["overrides"] = overrides
    g = write_yaml(chdir_tmp / "bad.yaml", bad)
    for argv in (["validate", str(g)], ["run", str(g), "--out", "D", "--quiet"]):
        assert main(argv) == 2
        one_line_error(capsys, expect)
    assert snapshot(chdir_tmp / "D") == before


def test_2_compare_into_a_compare_folder_fails_before_touching_it(jet, chdir_tmp, capsys):
    c = chdir_tmp / "C"
    c.mkdir()
    (c / "run.json").write_text('{"tool": "ailc", "kind": "compare"}\n')
    (c / "compare.md").write_text("an earlier comparison\n")
    before = snapshot(c)
    bad = copy.deepcopy(jet)
    bad["plant"]["overrides"] = UNTRIMMABLE
    g = write_yaml(chdir_tmp / "bad.yaml", bad)
    assert main(["compare", str(g), "--out", "C", "--quiet"]) == 2
    one_line_error(capsys, "JSBSim could not trim")
    assert snapshot(c) == before


def test_validate_says_it_trimmed(jet, chdir_tmp, capsys):
    f = write_yaml(chdir_tmp / "s.yaml", jet)
    assert main(["validate", str(f)]) == 0
    assert "JSBSim 737 built and trimmed, controller ailc resolved" in capsys.readouterr().out


def test_4_an_aircraft_profile_edited_before_a_resume_is_refused(jet, chdir_tmp, capsys, monkeypatch):
    interrupted_run(jet, chdir_tmp, capsys, monkeypatch, 1)
    before = snapshot(chdir_tmp / "D")
    profile = chdir_tmp / "737.yaml"
    original = profile.read_text()
    profile.write_text(original.replace("altitude_ft: 20000.0", "altitude_ft: 21000.0"))
    assert profile.read_text() != original
    assert main(["run", "--resume", "D", "--quiet"]) == 2
    one_line_error(capsys, "the files the plant reads (aircraft profile, model) changed", "cannot be resumed")
    assert snapshot(chdir_tmp / "D") == before
    profile.write_text(original + "\n# a comment changes nothing that is flown\n")
    assert main(["run", "--resume", "D", "--quiet"]) == 0


def test_sigint_in_jsbsim_ends_130_and_the_logger_is_a_registered_callback(jet, chdir_tmp):
    """JSBSim calls its logger from C++: a Ctrl-C there is delivered again once it returned."""
    from jsbsim_bridge.fdm import _QuietLogger

    assert _QuietLogger.message.__code__ in CALLBACKS and _QuietLogger.flush.__code__ in CALLBACKS
    jet["trials"] = 200
    f = write_yaml(chdir_tmp / "s.yaml", jet)
    env = dict(os.environ, PYTHONPATH=str(REPO))
    proc = subprocess.Popen(
        [sys.executable, "-m", "ailc", "run", str(f), "--out", "D", "--quiet"],
        env=env,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.time() + 60
    while time.time() < deadline and not (chdir_tmp / "D" / "checkpoint.npz").exists():
        time.sleep(0.05)
    for _ in range(5):  # several, to land in trims and steps alike
        proc.send_signal(signal.SIGINT)
        time.sleep(0.002)
    err = proc.communicate(timeout=60)[1]
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "Continue with: ailc run --resume D" in err
