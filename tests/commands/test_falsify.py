"""ailc falsify on the reduced model (cheap: 2 trials of 0.5 s per campaign): every evaluation
recorded, a killed search resumed ends with the same bytes, cases/worst.yaml reproduces the
reported robustness to 1e-12 under ailc run, bad files are one line naming the file and key,
and the shipped falsification files validate."""

import copy
import json

import pytest
import yaml
from conftest import write_yaml

from ailc.cli import main
from ailc.commands.falsify import search


@pytest.fixture
def fals(small, tmp_path):
    raw = copy.deepcopy(small)
    raw["trials"], raw["time"], raw["traces"] = 2, {"T": 0.5, "dt": 0.001}, {"keep": []}
    base = write_yaml(tmp_path / "base.yaml", raw)
    spec = {
        "name": "t",
        "base": str(base),
        "keys": {
            "plant.params.M_delta": {"uniform": [0.5, 2.5]},
            "reference.amplitude": {"uniform": [0.2, 2.0]},
            "controller.c2": {"choice": [2, 3]},
        },
        "requirements": {
            "learned": {"over": "trials", "at": "last", "formula": "always(max_abs_z1 <= 0.2)"},
            "elevator": {"over": "trace", "formula": "always(abs(u) <= 3000)", "scale": 1000},
        },
        "optimizer": {"method": "differential_evolution", "seed": 4, "popsize": 2, "init": "latinhypercube"},
        "budget": 8,
        "compare": "random",
    }
    return write_yaml(tmp_path / "f.yaml", spec)


def _bytes(folder):
    names = [
        "falsify.csv",
        "falsify.json",
        "cases/worst.yaml",
        *sorted(p.relative_to(folder).as_posix() for p in (folder / "cases").glob("*.json")),
    ]
    return {n: (folder / n).read_bytes() for n in names}


def test_search_records_every_evaluation_and_worst_yaml_reproduces_it(fals, tmp_path, monkeypatch):
    out = tmp_path / "a"
    assert main(["falsify", str(fals), "--out", str(out), "--workers", "1", "--quiet"]) == 0
    res = json.loads((out / "falsify.json").read_text())
    rows = res["rows"]
    assert [r["method"] for r in rows] == ["optimizer"] * 8 + ["random"] * 8
    assert len((out / "falsify.csv").read_text().splitlines()) == 17
    worst = min(rows, key=lambda r: r["robustness"])
    assert res["summary"]["worst"]["eval"] == worst["eval"]
    assert worst["robustness"] == min(worst["req_learned"], worst["req_elevator"])
    assert (worst["robustness"] < 0) == bool(worst["violated"])
    for r in rows:  # each value within its box, the choice one of its values
        assert 0.5 <= r["plant.params.M_delta"] <= 2.5 and r["controller.c2"] in (2, 3)
    md = (out / "falsify.md").read_text()
    assert "## Optimiser against random sampling" in md and "the same to 1e-12" in md
    monkeypatch.chdir(tmp_path)
    assert main(["run", str(out / "cases" / "worst.yaml"), "--out", str(tmp_path / "w"), "--quiet"]) in (0, 1)
    again = json.loads((tmp_path / "w" / "summary.json").read_text())["requirements"]
    assert abs(again["robustness"] - worst["robustness"]) <= 1e-12
    # a killed search, resumed, ends with the same bytes (the optimiser replays from its seed)
    calls = [0]
    real = search.run_case

    def dies(*a):
        calls[0] += 1
        if calls[0] == 6:
            raise KeyboardInterrupt
        return real(*a)

    monkeypatch.setattr(search, "run_case", dies)
    b = tmp_path / "b"
    assert main(["falsify", str(fals), "--out", str(b), "--workers", "1", "--quiet"]) == 130
    assert len(list((b / "cases").glob("e*.json"))) == 5 and not (b / "falsify.csv").exists()
    monkeypatch.setattr(search, "run_case", real)
    assert main(["falsify", "--resume", str(b), "--workers", "1", "--quiet"]) == 0
    assert _bytes(b) == _bytes(out)


BAD = [
    ("name: x\nbase: BASE\n", "keys: "),
    (
        "name: x\nbase: BASE\nkeys: {plant.params.M_delta: {normal: [1, 2]}}\n",
        "keys.plant.params.M_delta: must be",
    ),
    (
        "name: x\nbase: BASE\nkeys: {plant.params.M_delta: {uniform: [2, 1]}}\n",
        "keys.plant.params.M_delta.uniform",
    ),
    ("name: x\nbase: BASE\nkeys: {trials: {uniform: [1, 2]}}\n", "keys.trials: is not a key"),
    (
        "name: x\nbase: BASE\nkeys: {plant.params.M_delta: {uniform: [1, 2]}}\noptimizer: {method: nelder}\n",
        "optimizer.method: ",
    ),
    ("name: x\nbase: BASE\nkeys: {plant.params.M_delta: {uniform: [1, 2]}}\nbudget: 0\n", "budget: must be"),
    ("name: x\nbase: BASE\nkeys: {plant.params.M_delta: {uniform: [1, 2]}}\nfoo: 1\n", "foo: unknown key"),
    (
        "name: x\nbase: BASE\nkeys: {plant.params.M_delta: {uniform: [1, 2]}}\n"
        "requirements: {r: {over: trace, formula: 'always(w < 1)'}}\n",
        "requirements.r.formula: unknown signal",
    ),
    ("name: x\nbase: NOREQ\nkeys: {plant.params.M_delta: {uniform: [1, 2]}}\n", "requirements: neither"),
    ("name: x\nbase: BASE\nkeys: {plant.params.nope: {uniform: [1, 2]}}\n", "nope"),
]


@pytest.mark.parametrize("text, words", BAD, ids=[w[:40] for _, w in BAD])
def test_bad_falsification_files_give_one_line_and_write_nothing(fals, tmp_path, capsys, text, words):
    noreq = yaml.safe_load(fals.read_text())
    base = noreq["base"]
    f = tmp_path / "bad.yaml"
    f.write_text(text.replace("NOREQ", base).replace("BASE", str(fals.parent / "withreq.yaml")))
    raw = yaml.safe_load(open(base))
    raw["requirements"] = noreq["requirements"]
    write_yaml(fals.parent / "withreq.yaml", raw)
    assert main(["falsify", str(f), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and words in err and err.startswith(str(f)), err
    assert not (tmp_path / "out").exists()


def test_the_shipped_falsification_files_validate():
    from ailc.commands.falsify.spec import load_falsification
    from ailc.core.catalog import find_falsification, shipped

    assert set(shipped("falsify")) == {"paper_tuned_assumption3", "jsbsim_737_dispersion"}
    for name in shipped("falsify"):
        spec = load_falsification(find_falsification(name))
        assert spec.base.requirements and spec.compare == "random" and spec.budget >= 30
