"""Works from anywhere: shipped profiles and scenarios by name, relative paths read from the
file that names them, a missing file named by the path tried, and a plain (non-editable)
install that runs a shipped scenario from an empty folder."""

from __future__ import annotations

import os
import pathlib
import subprocess
import sys
import venv

import pytest
import yaml
from conftest import REPO, write_yaml

from ailc.cli import main
from ailc.core.catalog import find_scenario, shipped
from ailc.core.errors import AILCError
from ailc.scenario.file import load_scenario


def jsbsim_scenario(aircraft) -> dict:
    data = yaml.safe_load((REPO / "scenarios" / "jsbsim_737.yaml").read_text())
    data["plant"]["aircraft"] = aircraft
    return data


def test_everything_in_aircraft_and_scenarios_ships():
    assert set(shipped("aircraft")) == {p.stem for p in (REPO / "aircraft").glob("*.yaml")}
    assert set(shipped("scenarios")) == {p.stem for p in (REPO / "scenarios").glob("*.yaml")}


def test_a_profile_path_is_read_from_the_scenarios_folder(chdir_tmp):
    (chdir_tmp / "deep" / "planes").mkdir(parents=True)
    (chdir_tmp / "deep" / "planes" / "mine.yaml").write_text((REPO / "aircraft" / "A320.yaml").read_text())
    f = write_yaml(chdir_tmp / "deep" / "s.yaml", jsbsim_scenario("planes/mine.yaml"))
    os.chdir(chdir_tmp / "deep" / "planes")  # the current folder plays no part
    s = load_scenario(f)
    assert s.plant["aircraft"] == str(chdir_tmp / "deep" / "planes" / "mine.yaml")  # absolute from here on
    assert load_scenario(f).resume_digest() == s.resume_digest()


def test_a_missing_profile_names_the_path_it_tried_and_the_shipped_name(chdir_tmp, capsys):
    (chdir_tmp / "aircraft").mkdir()
    (chdir_tmp / "aircraft" / "737.yaml").write_text((REPO / "aircraft" / "737.yaml").read_text())
    (chdir_tmp / "sub").mkdir()
    f = write_yaml(chdir_tmp / "sub" / "s.yaml", jsbsim_scenario("aircraft/737.yaml"))
    assert main(["validate", str(f)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    tried = chdir_tmp / "sub" / "aircraft" / "737.yaml"
    assert len(err) == 1 and err[0].startswith(f"{f}: plant.aircraft: no such aircraft profile: {tried}")
    assert "exists in the current folder" in err[0]
    assert "the shipped aircraft profile is named '737'" in err[0]


def test_an_unknown_shipped_name_lists_what_ships(chdir_tmp, capsys):
    f = write_yaml(chdir_tmp / "s.yaml", jsbsim_scenario("747"))
    assert main(["validate", str(f)]) == 2
    assert (
        "plant.aircraft: no shipped aircraft profile '747' (shipped: 737, A320, c172x, f16, "
        "global5000" in capsys.readouterr().err
    )


def test_a_shipped_scenario_runs_by_name_from_an_empty_folder(chdir_tmp, capsys):
    assert main(["run", "paper_tuned", "--trials", "1", "--quiet"]) == 0
    run = chdir_tmp / "runs" / "paper_tuned"
    assert (run / "trials.csv").is_file() and (run / "run.json").is_file()
    report = (run / "report.md").read_text()
    assert f"scenario file: `{REPO / 'scenarios' / 'paper_tuned.yaml'}`" in report
    os.chdir(run)  # resume reads the copy with the original's folder
    assert main(["run", "--resume", ".", "--trials", "2", "--quiet"]) == 0


def test_a_bare_name_that_is_also_a_file_here_is_refused(chdir_tmp):
    (chdir_tmp / "paper_tuned.yaml").write_text("name: mine\n")
    with pytest.raises(AILCError, match=r"both the shipped scenario and ./paper_tuned.yaml here"):
        find_scenario("paper_tuned")
    assert find_scenario("./paper_tuned.yaml").read_text() == "name: mine\n"
    with pytest.raises(AILCError, match=r"no shipped scenario of that name \(shipped: jsbsim_737"):
        find_scenario("nope")


def test_list_shows_what_ships(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    for name in [*shipped("aircraft"), *shipped("scenarios")]:
        assert f"  {name} " in out


@pytest.mark.skipif(os.environ.get("AILC_SKIP_INSTALL_TEST") == "1", reason="AILC_SKIP_INSTALL_TEST=1")
def test_a_plain_install_runs_a_shipped_scenario_by_name(tmp_path):
    """Build the wheel, install it (not editable) into a fresh venv, run from an empty folder.

    To keep CI fast the venv borrows the test environment's installed dependencies (numpy,
    numba, jsbsim, ...) through a .pth line instead of installing them again; the package
    itself, with its shipped profiles and scenarios, comes from the wheel alone (the
    checkout's editable hook is not active there, and the test checks where ailc comes from).
    """
    wheels = tmp_path / "wheels"
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(wheels), str(REPO)],
        check=True,
        capture_output=True,
    )
    env_dir = tmp_path / "venv"
    venv.create(env_dir, with_pip=True)
    py = env_dir / "bin" / "python"
    # (without PYTHONPATH: a checkout on it, with its egg-info, would make pip skip the wheel as installed)
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    subprocess.run(
        [str(py), "-m", "pip", "install", "-q", "--no-deps", *map(str, wheels.glob("*.whl"))],
        check=True,
        capture_output=True,
        env=env,
    )
    site = subprocess.run(
        [str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout.strip()
    deps = os.path.dirname(os.path.dirname(yaml.__file__))  # where this environment's packages are
    pathlib.Path(site, "borrowed_dependencies.pth").write_text(deps + "\n")
    work = tmp_path / "work"
    work.mkdir()
    where = subprocess.run(
        [str(py), "-c", "import ailc; print(ailc.__file__)"],
        cwd=work,
        env=env,
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    assert str(env_dir) in where  # the installed copy, not the checkout
    r = subprocess.run(
        [str(py), "-m", "ailc", "run", "paper_tuned", "--trials", "1", "--quiet"],
        cwd=work,
        env=env,
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    assert (work / "runs" / "paper_tuned" / "report.md").is_file()
    # (JSBSim itself finds its data only in an environment of its own, not borrowed: the
    # shipped profiles are listed here, and flown by the jsbsim tests.)
    r = subprocess.run([str(py), "-m", "ailc", "list"], cwd=work, env=env, capture_output=True, text=True)
    assert r.returncode == 0 and "  737 " in r.stdout and "  paper_tuned " in r.stdout, r.stderr
