"""ailc falsify on the reduced model (cheap: 2 trials of 0.5 s per campaign): every evaluation
recorded, a killed search resumed ends with the same bytes, cases/worst.yaml reproduces the
reported robustness to 1e-12 under ailc run, bad files are one line naming the file and key,
and the shipped falsification files validate. ``ailc.falsify`` in memory writes nothing, and
saved gives the folder the function and the command fly into, byte for byte."""

import copy
import json

import pytest
import yaml
from conftest import write_yaml

import ailc
from ailc.cli import main
from ailc.commands.falsify import search
from ailc.core.errors import AILCError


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

    assert set(shipped("falsify")) == {
        "paper_tuned_assumption3",
        "jsbsim_737_dispersion",
        "paper_tuned_learning_box",
        "paper_tuned_elevator_box",
    }
    for name in shipped("falsify"):
        spec = load_falsification(find_falsification(name))
        assert spec.base.requirements and spec.compare == "random" and spec.budget >= 30


def _folder_bytes(folder):
    """Every file of a falsification folder that equal searches give byte for byte: falsify.csv and
    .json, the plan, cases/ (scenarios and records) and the worst case's run folder's results."""
    worst = folder / "worst"
    names = ["falsify_plan.json", "worst/trials.csv", "worst/checkpoint.npz", "worst/scenario.yaml"]
    names += [f"worst/traces/{p.name}" for p in sorted((worst / "traces").glob("*.npz"))]
    return (
        _bytes(folder)
        | {n: (folder / n).read_bytes() for n in names}
        | {p.relative_to(folder).as_posix(): p.read_bytes() for p in (folder / "cases").glob("*.yaml")}
    )


def test_falsify_in_memory_writes_nothing_and_saved_is_the_folder_flown_into(
    fals, tmp_path, monkeypatch, capsys
):
    monkeypatch.setattr("ailc.reports.run.write_figures", lambda run_dir, figures: {})  # (not compared)
    monkeypatch.setattr("ailc.commands.falsify.report.write_figures", lambda out, figures: {})
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    r = ailc.falsify(fals, budget=4, workers=1)
    assert list(work.iterdir()) == [] and r.folder is None and r.paths == {}
    assert r.worst_run is not None and r.worst_run.folder is None and r.exit_code == 0
    ev = r.evaluations
    assert [e.id for e in ev] == [f"e{i:04d}" for i in range(1, 5)] + [f"r{i:04d}" for i in range(1, 5)]
    assert r.worst == min(ev, key=lambda e: e.robustness) and r.worst.values.keys() == {*r.spec.keys}
    assert r.optimizer.evaluations == r.random.evaluations == 4
    assert r.worst_requirements["robustness"] == r.worst.robustness
    assert r.headline.startswith(f"worst robustness {r.worst.robustness:.6g} at {r.worst.id}")
    assert list(r.to_pandas().index) == [e.id for e in ev]
    # saved from memory, and flown into the folder by the command: the same bytes
    saved = r.save(tmp_path / "saved")
    capsys.readouterr()
    assert (
        main(["falsify", str(fals), "--budget", "4", "--out", str(tmp_path / "cli"), "--workers", "1"]) == 0
    )
    assert capsys.readouterr().out == f"{tmp_path / 'cli'}/falsify.md: {r.headline}\n"
    assert _folder_bytes(tmp_path / "saved") == _folder_bytes(tmp_path / "cli")
    assert r.summary() == saved.summary() == json.loads((tmp_path / "cli" / "falsify.json").read_text())
    # a folder saved from memory resumes as the command's does: every evaluation recorded, none flown
    again = ailc.falsify(resume=tmp_path / "saved", workers=1)
    assert again.search.timing["campaigns_this_run"] == 0 and again.folder == tmp_path / "saved"
    assert again.worst_run.folder == tmp_path / "saved" / "worst"
    assert again.worst_requirements == r.worst_requirements and again.headline == r.headline
    assert _folder_bytes(tmp_path / "saved") == _folder_bytes(tmp_path / "cli")
    assert list(work.iterdir()) == []


def test_falsify_bad_options_are_the_commands_one_line_errors(fals, tmp_path, capsys):
    for kw, words in [
        ({"budget": 0}, "--budget: a number of campaigns >= 1, got 0"),
        ({"trials": 0}, "--trials: must be >= 1, got 0"),
        ({"workers": 0}, "--workers: must be >= 1, got 0"),
    ]:
        with pytest.raises(AILCError) as err:
            ailc.falsify(fals, out=tmp_path / "x", **kw)
        assert str(err.value) == words
        option = next(iter(kw))
        assert main(["falsify", str(fals), f"--{option}", "0", "--out", str(tmp_path / "x")]) == 2
        assert capsys.readouterr().err == words + "\n"
    with pytest.raises(AILCError, match="takes no file, --out, --trials, --budget or --compare"):
        ailc.falsify(fals, resume=tmp_path)
    with pytest.raises(AILCError, match="give a falsification FILE"):
        ailc.falsify()
    assert not (tmp_path / "x").exists()
