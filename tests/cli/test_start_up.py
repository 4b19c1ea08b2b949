"""The commands that fly no trial import no compiled kernel: numba is imported only when a trial
flies (issue 12: ``ailc validate`` <= 0.3 s, and numba's import alone takes ~0.3 s), scipy only
when a baseline's design (the Riccati equation, the Q filter) needs it. Each command runs in a
fresh interpreter, which then says which of them it imported."""

import copy
import json
import subprocess
import sys

import pytest
from conftest import SMALL, write_yaml

# main() of the command line, then the heavy modules found in sys.modules (JSON on the last line)
PROBE = (
    "import json, sys\n"
    "from ailc.cli import main\n"
    "rc = main(sys.argv[1:])\n"
    "print(json.dumps({'rc': rc, 'numba': 'numba' in sys.modules, 'scipy': 'scipy' in sys.modules}))\n"
)


def _imported(args, cwd) -> dict:
    out = subprocess.run(
        [sys.executable, "-c", PROBE, *args], cwd=cwd, capture_output=True, text=True, timeout=120
    )
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.splitlines()[-1])


def _small(**changes) -> dict:
    s = copy.deepcopy(SMALL)
    s.update(changes)
    return s


#: scenarios written beside the shipped ones: every kind of sampled disturbance, the continuous mode
WRITTEN = {
    "disturbed": _small(
        disturbances={
            "gust": {"sigma_mps": 2.0, "seed": 1},
            "sensor": {"noise": [1e-4, 1e-4, 1e-4], "seed": 2, "delay_samples": 1},
            "actuator": {"delay_samples": 1, "lag_s": 0.002, "gain": 0.9},
        }
    ),
    "continuous": _small(time={**SMALL["time"], "mode": "continuous"}),
}


# (``ailc schema`` loads every plant class, the JSBSim plant's among them: none imports its kernel)
@pytest.mark.parametrize(
    "args",
    [
        ["validate", "paper"],
        ["validate", "paper_tuned"],
        ["validate", "paper_tuned_initial_error"],
        ["list"],
        ["schema", "sweep"],
    ],
    ids=lambda a: "_".join(a),
)
def test_validate_and_list_import_neither_numba_nor_scipy(args, tmp_path):
    got = _imported(args, tmp_path)
    assert got == {"rc": 0, "numba": False, "scipy": False}


@pytest.mark.parametrize("name", sorted(WRITTEN))
def test_validate_of_disturbed_and_continuous_scenarios_imports_neither(name, tmp_path):
    path = write_yaml(tmp_path / f"{name}.yaml", WRITTEN[name])
    assert _imported(["validate", str(path)], tmp_path) == {"rc": 0, "numba": False, "scipy": False}


@pytest.mark.parametrize("kind", ["lqr", "pd_ilc"])
def test_validate_of_a_baseline_imports_no_numba(kind, tmp_path):
    """Its design is part of the check (a Riccati equation without a stabilising solution is
    refused before a trial), so scipy is imported here; numba is not."""
    s = _small(controller={"type": kind, "model": dict(SMALL["plant"]["params"])})
    path = write_yaml(tmp_path / f"{kind}.yaml", s)
    got = _imported(["validate", str(path)], tmp_path)
    assert got["rc"] == 0 and not got["numba"], got


@pytest.mark.jsbsim
@pytest.mark.parametrize("name", ["jsbsim_737", "jsbsim_737_sensor_noise"])
def test_validate_of_a_jsbsim_scenario_imports_neither(name, tmp_path):
    """The JSBSim plant is built, trimmed and reset by validate; its kernel is made only when a
    trial asks for it."""
    assert _imported(["validate", name], tmp_path) == {"rc": 0, "numba": False, "scipy": False}
