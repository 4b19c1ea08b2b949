"""ailc probability on the reduced model (cheap: 2 trials of 0.5 s per campaign): the folder's
numbers agree with each other, cases/worst.yaml flies under ailc run to its recorded robustness,
a killed estimate resumed ends with the same bytes as one never killed (and as one saved from
memory: the same seed gives the same bytes), and a bad input is one line naming the file and key."""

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
def prob(small, tmp_path):
    raw = copy.deepcopy(small)
    raw["trials"], raw["time"], raw["traces"] = 2, {"T": 0.5, "dt": 0.001}, {"keep": []}
    base = write_yaml(tmp_path / "base.yaml", raw)
    spec = {
        "name": "t",
        "base": str(base),
        "keys": {
            "plant.params.M_delta": {"normal": [1.5, 0.3]},
            "reference.amplitude": {"normal": [1.0, 0.2]},
        },
        "requirements": {"elevator": {"over": "trace", "formula": "always(abs(u) <= 3000)", "scale": 1000}},
        "method": "subset",
        "budget": 60,
        "level_samples": 20,
        "batch": 10,
        "seed": 3,
    }
    return write_yaml(tmp_path / "p.yaml", spec)


def _bytes(folder):
    names = ["probability.csv", "probability.json", "probability.md", "cases/worst.yaml"]
    names += sorted(p.relative_to(folder).as_posix() for p in (folder / "cases").glob("p*.*"))
    # (the report names its folder)
    return {n: (folder / n).read_bytes().replace(f"{folder}/".encode(), b"DIR/") for n in names}


def test_subset_into_a_folder_worst_reproduces_and_resume_gives_the_same_bytes(prob, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # (the report names the base scenario relative to it)
    out = tmp_path / "a"
    assert main(["probability", str(prob), "--out", str(out), "--workers", "1", "--quiet"]) == 0
    res = json.loads((out / "probability.json").read_text())
    rows = (out / "probability.csv").read_text().splitlines()[1:]
    assert res["method"] == "subset" and res["campaigns"] == len(rows) == 20 * len(res["levels"])
    assert len(res["levels"]) >= 2 and res["levels"][-1]["threshold"] == 0.0
    lv = res["levels"]
    assert res["p_f"] == pytest.approx(
        lv[0]["probability"] * lv[1]["probability"] if len(lv) == 2 else lv[-1]["p_f"]
    )
    assert res["ci95"][0] < res["p_f"] < res["ci95"][1] and res["cov"] <= res["cov_upper"]
    # the last level's failing cases are those listed, each with robustness < 0
    fails = [r.split(",") for r in rows if float(r.split(",")[4]) < 0]
    assert res["failing"] == [f[0] for f in fails] and res["failures"] == len(fails)
    md = (out / "probability.md").read_text()
    assert md.count("P(violation) = ") == 1 and "subset simulation, " in md and "## The levels" in md
    worst = res["worst"]
    assert worst["eval"] in res["failing"] and worst["robustness"] < 0
    assert main(["run", str(out / "cases" / "worst.yaml"), "--out", str(tmp_path / "w"), "--quiet"]) in (0, 1)
    again = json.loads((tmp_path / "w" / "summary.json").read_text())["requirements"]
    assert abs(again["robustness"] - worst["robustness"]) <= 1e-12
    # killed after 25 campaigns (in the second level), resumed: the same bytes
    calls = [0]
    real = search.run_case

    def dies(*a):
        calls[0] += 1
        if calls[0] == 26:
            raise KeyboardInterrupt
        return real(*a)

    monkeypatch.setattr(search, "run_case", dies)
    b = tmp_path / "b"
    assert main(["probability", str(prob), "--out", str(b), "--workers", "1", "--quiet"]) == 130
    assert len(list((b / "cases").glob("p*.json"))) == 25 and not (b / "probability.json").exists()
    monkeypatch.setattr(search, "run_case", real)
    assert main(["probability", "--resume", str(b), "--workers", "1", "--quiet"]) == 0
    assert _bytes(b) == _bytes(out)
    assert json.loads((b / "timing.json").read_text())["campaigns_this_run"] == len(rows) - 25


def test_in_memory_writes_nothing_and_saved_is_the_folder_flown_into(prob, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    p = ailc.probability(prob, budget=40, workers=1)
    assert p.folder is None and not (tmp_path / "runs").exists()
    assert p.spec.method == "subset" and p.campaigns == len(p.rows) and p.ci95[0] < p.p_f < p.ci95[1]
    assert p.statement.startswith("P(violation) = ") and f"{p.campaigns:,} campaigns" in p.statement
    assert p.summary()["p_f"] == p.p_f and len(p.to_pandas()) == p.campaigns
    p.save(tmp_path / "saved")
    assert main(["probability", str(prob), "--budget", "40", "--out", str(tmp_path / "cli"), "--quiet"]) == 0
    assert _bytes(tmp_path / "saved") == _bytes(tmp_path / "cli")


@pytest.mark.parametrize("method", ["form_is", "monte_carlo"])
def test_the_other_methods_state_what_they_did(prob, method):
    text = yaml.safe_load(prob.read_text()) | {"method": method, "budget": 40, "target_cov": 0.0}
    write_yaml(prob, text)
    p = ailc.probability(prob, workers=1)
    assert p.estimate.method == method and p.campaigns <= 40 and p.ci95[0] <= p.p_f <= p.ci95[1]
    if method == "form_is":  # FORM's design point is on the failure boundary, beta its distance
        assert p.estimate.beta > 0 and p.estimate.design_point is not None
        assert sum(v * v for v in p.estimate.design_point_u) ** 0.5 == pytest.approx(
            p.estimate.beta, rel=1e-6
        )
        assert [s.name for s in p.estimate.stages] == ["FORM", "importance sampling"]
    else:  # crude Monte Carlo: k violations in n, Clopper-Pearson
        assert p.p_f == pytest.approx(p.estimate.failures / p.campaigns) and p.estimate.failures == len(
            p.failing
        )


BAD = [
    ("keys: {plant.params.M_delta: {gauss: [1, 2]}}", "keys.plant.params.M_delta: must be one of"),
    ("keys: {plant.params.M_delta: {normal: [1, -2]}}", "keys.plant.params.M_delta.normal: sd must be > 0"),
    ("keys: {plant.params.M_delta: {uniform: [2, 1]}}", "uniform: must have low < high"),
    ("keys: {plant.params.M_delta: {truncated_normal: [1, 1, 2]}}", "must have 4 entries"),
    ("keys: {trials: {normal: [1, 2]}}", "keys.trials: is not a key"),
    ("keys: {plant.params.nope: {normal: [1, 0.1]}}", "nope"),
    ("correlation: [[1, 0.5], [0.4, 1]]", "correlation[0][1]: must equal"),
    ("correlation: [[1, 0.99999, 0], [0.99999, 1, 0], [0, 0, 1]]", "correlation: must be 2 x 2"),
    ("correlation: [[1, 1.5], [1.5, 1]]", "correlation[0][1]"),
    ("method: bayes", "method: must be one of subset, form_is, monte_carlo"),
    ("budget: 0", "budget: must be"),
    ("seed: -1", "seed: must be"),
    ("batch: 0", "batch: must be"),
    ("level_samples: 25", "level_samples: must be a multiple of batch"),
    ("target_cov: -1", "target_cov: must be"),
    ("form_calls: 1", "form_calls: must be"),
    ("foo: 1", "foo: unknown key"),
    ("requirements: {r: {over: trace, formula: 'always(w < 1)'}}", "requirements.r.formula: unknown signal"),
]


@pytest.mark.parametrize("line, words", BAD, ids=[w[:40] for _, w in BAD])
def test_bad_probability_files_give_one_line_and_write_nothing(prob, tmp_path, capsys, line, words):
    raw = yaml.safe_load(prob.read_text()) | yaml.safe_load(line)
    bad = write_yaml(tmp_path / "bad.yaml", raw)
    out = tmp_path / "never"
    assert main(["probability", str(bad), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and words in err and "bad.yaml" in err, err
    assert not out.exists()


def test_bad_options_are_one_line_errors(prob, tmp_path):
    for kw, words in [
        ({"budget": 0}, "--budget: "),
        ({"trials": 0}, "--trials: "),
        ({"workers": 0}, "--workers: "),
        ({"resume": tmp_path, "budget": 3}, "takes no file"),
    ]:
        with pytest.raises(AILCError, match=words):
            ailc.probability(None if "resume" in kw else prob, **kw)
    with pytest.raises(AILCError, match="not a probability folder"):
        ailc.probability(resume=tmp_path)


def test_the_shipped_probability_files_validate_and_meet_their_schema():
    from test_schema import SCHEMAS, errors

    from ailc.commands.schema import json_schema as js
    from ailc.core.fileio import read_yaml

    files = sorted((SCHEMAS.parent / "scenarios" / "probability").glob("*.yaml"))
    assert files
    for path in files:
        assert path.read_text().splitlines()[0] == js.editor_line(path, SCHEMAS, "probability")
        assert errors(js.document("probability"), read_yaml(path)) == []
        r = ailc.validate(path)
        assert r.file_kind == "probability" and r.line.endswith(")") and "OK (probability " in r.line
