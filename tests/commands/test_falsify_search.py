"""The falsification search pinned on a problem with a closed-form worst case (issue 36: a search
that maximised, a box's range halved, a resume replaying one evaluation fewer or a seed ignored
must each fail a test here), the corner stage apart from the search proper, and the samplers'
determinism and resume on the reduced model.

The closed-form problem flies through the search's one loop (:class:`search.Evaluator`, the
runner, the records), its campaign replaced by a plain function of the case's key values: the
robustness of case (M, A) (M = plant.params.M_delta over [0.5, 2.5], A = reference.amplitude
over [0.2, 2.0]) is ``(1.5 - M) / 2 + 4 (A - 1.3)^2``, least at the box's edge M = 2.5 with
A = 1.3: -0.5. No corner violates (the least corner is 1.46)."""

import copy
import json
import math
import statistics

import pytest
import yaml
from conftest import write_yaml

from ailc.batch.case import ROW_COLUMNS
from ailc.batch.runner import make_runner
from ailc.cli import main
from ailc.commands.falsify import search
from ailc.commands.falsify.spec import parse_falsification

M_BOX, A_BOX = (0.5, 2.5), (0.2, 2.0)
WORST_M, WORST_A, WORST = 2.5, 1.3, -0.5


def closed_form(m: float, a: float) -> float:
    """The robustness of case (M_delta m, amplitude a): least -0.5 at (2.5, 1.3)."""
    return (1.5 - m) / 2 + 4 * (a - 1.3) ** 2


def fake_case(data, path, base_dir, criteria, run_dir):
    """A case's row as run_case gives it, its robustness the closed form of its key values."""
    r = closed_form(data["plant"]["params"]["M_delta"], data["reference"]["amplitude"])
    return {c: "" for c in ROW_COLUMNS} | {
        "robustness": r,
        "violated": "r" if r < 0 else "",
        "req_r": r,
        "pass": int(r >= 0),
    }


@pytest.fixture
def base(small, tmp_path):
    raw = copy.deepcopy(small)
    raw["trials"], raw["time"], raw["traces"] = 2, {"T": 0.2, "dt": 0.001}, {"keep": []}
    return write_yaml(tmp_path / "base.yaml", raw)


def _raw(base, method="tpe", seed=1, budget=40, **opt):
    return {
        "name": "cf",
        "base": str(base),
        "keys": {
            "plant.params.M_delta": {"uniform": list(M_BOX)},
            "reference.amplitude": {"uniform": list(A_BOX)},
        },
        "requirements": {"r": {"over": "trials", "formula": "always(max_abs_z1 <= 1)"}},
        "optimizer": {"method": method, "seed": seed, **opt},
        "budget": budget,
    }


def _search(base, tmp_path, monkeypatch, out=None, **kw):
    monkeypatch.setattr(search, "run_case", fake_case)
    spec = parse_falsification(_raw(base, **kw), "cf.yaml", tmp_path)
    with make_runner(1) as runner:
        return search.run_search(spec, out, runner)


def _text(s) -> str:
    """falsify.json's text for search ``s`` (keys sorted, as the file holds them)."""
    return json.dumps(search.falsify_json(s), sort_keys=True)


def test_corners_of_the_closed_form_do_not_violate():
    """(The problem's premise: a search that only flew the corners would find nothing.)"""
    corners = [closed_form(m, a) for m in M_BOX for a in A_BOX]
    assert min(corners) == pytest.approx(1.46) and all(c > 0 for c in corners)


@pytest.mark.parametrize(
    "method, budget, tol",
    [("tpe", 40, 0.1), ("cmaes", 60, 0.1), ("differential_evolution", 60, 0.1), ("gp", 24, 0.02)],
)
def test_search_finds_the_closed_form_worst_case_at_the_box_edge(
    base, tmp_path, monkeypatch, method, budget, tol
):
    """Each method ends within ``tol`` of the least robustness, at the box's edge M = 2.5: a search
    that maximised ends far above it (its worst is 4.34), one over half the range cannot go below
    (1.5 - 1.5) / 2 = 0 (M <= 1.5); every value inside the box."""
    kw = {"popsize": 5, "init": "latinhypercube"} if method == "differential_evolution" else {}
    s = _search(base, tmp_path, monkeypatch, method=method, budget=budget, **kw)
    assert len(s.rows) == budget and [r["eval"] for r in s.rows] == [
        f"e{i:04d}" for i in range(1, budget + 1)
    ]
    w = s.worst
    assert WORST <= w["robustness"] <= WORST + tol, w
    assert w["plant.params.M_delta"] >= WORST_M - 2 * tol and abs(w["reference.amplitude"] - WORST_A) <= 0.3
    for r in s.rows:  # the row's values are the box's at its unit-cube point, and reach both halves
        assert (
            M_BOX[0] <= r["plant.params.M_delta"] <= M_BOX[1]
            and A_BOX[0] <= r["reference.amplitude"] <= A_BOX[1]
        )
        assert r["robustness"] == pytest.approx(
            closed_form(r["plant.params.M_delta"], r["reference.amplitude"])
        )
    assert max(r["plant.params.M_delta"] for r in s.rows) > 2.3 and min(r["x"][0] for r in s.rows) < 0.5
    assert search.first_violation(s.rows) is not None
    # it went downhill: its last 10 evaluations' median below half its first 10's (a maximiser's rises)
    rob = [r["robustness"] for r in s.rows]
    assert statistics.median(rob[-10:]) < statistics.median(rob[:10]) / 2


@pytest.mark.parametrize("method", ["tpe", "cmaes", "differential_evolution", "gp"])
def test_the_seed_decides_the_search_same_seed_same_points(base, tmp_path, monkeypatch, method):
    kw = {"popsize": 2, "init": "latinhypercube"} if method == "differential_evolution" else {}
    a = _search(base, tmp_path, monkeypatch, method=method, seed=3, budget=16, **kw)
    b = _search(base, tmp_path, monkeypatch, method=method, seed=3, budget=16, **kw)
    c = _search(base, tmp_path, monkeypatch, method=method, seed=4, budget=16, **kw)
    assert [r["x"] for r in a.rows] == [r["x"] for r in b.rows]
    assert _text(a) == _text(b)
    # another seed: other points from the first batch on (not one shared start)
    assert all(ra["x"] != rc["x"] for ra, rc in zip(a.rows[:4], c.rows[:4]))


def test_a_sampler_asks_batches_of_its_size_whatever_the_workers(base, tmp_path, monkeypatch):
    s = _search(base, tmp_path, monkeypatch, method="tpe", batch=3, budget=10)
    assert [r["batch"] for r in s.rows] == [0, 0, 0, 1, 1, 1, 2, 2, 2, 3]  # the last batch cut at the budget


@pytest.mark.parametrize("method", ["tpe", "cmaes", "gp"])
def test_a_killed_search_resumed_flies_only_what_is_missing_and_ends_the_same(
    base, tmp_path, monkeypatch, method
):
    """Killed after 7 of 14 evaluations (corners first: 4 of them), resumed: the same rows, and
    exactly the 7 missing flown again (replaying one fewer would fly 8)."""
    full = _search(base, tmp_path, monkeypatch, method=method, budget=14, corners=True, batch=3)
    folder = tmp_path / "f"
    (folder / search.CASES).mkdir(parents=True)
    calls = [0]

    def dies(*a):
        calls[0] += 1
        if calls[0] == 8:
            raise KeyboardInterrupt
        return fake_case(*a)

    monkeypatch.setattr(search, "run_case", dies)
    spec = parse_falsification(
        _raw(base, method=method, budget=14, corners=True, batch=3), "cf.yaml", tmp_path
    )
    with pytest.raises(KeyboardInterrupt), make_runner(1) as runner:
        search.run_search(spec, folder, runner)
    assert len(list((folder / search.CASES).glob("*.json"))) == 7
    monkeypatch.setattr(search, "run_case", fake_case)
    with make_runner(1) as runner:
        again = search.run_search(spec, folder, runner)
    assert again.timing["campaigns_this_run"] == 7
    assert _text(again) == _text(full)


def test_the_corner_stage_is_its_own_and_counted_in_the_budget(base, tmp_path, monkeypatch):
    s = _search(base, tmp_path, monkeypatch, method="tpe", budget=12, corners=True)
    assert [r["eval"] for r in s.rows] == [f"c{i:04d}" for i in range(1, 5)] + [
        f"e{i:04d}" for i in range(1, 9)
    ]
    assert sorted(tuple(r["x"]) for r in s.of("corners")) == [(0, 0), (0, 1), (1, 0), (1, 1)]
    summ = search.summary(s)
    assert summ["corners"] == {
        "evaluations": 4,
        "first_violation": None,
        "lowest_robustness": pytest.approx(1.46),
        "violations": 0,
    }
    o = summ["optimizer"]
    assert o["evaluations"] == 8
    if o["first_violation"] is not None:  # counted from the search proper's start, and from the corners'
        assert o["first_violation_counting_corners"] == o["first_violation"] + 4
    from ailc.commands.falsify.report import corners_line

    assert corners_line(s) == "corners: 4 flown, 0 violate"


def test_corner_stage_and_init_corners_or_too_many_corners_are_refused(base, tmp_path):
    from ailc.core.errors import ScenarioError

    with pytest.raises(ScenarioError, match="optimizer.init: corners flies the corners"):
        parse_falsification(
            _raw(base, method="differential_evolution", corners=True, init="corners"), "cf.yaml", tmp_path
        )
    with pytest.raises(
        ScenarioError, match="optimizer.corners: the box's 4 corners do not fit the budget of 3"
    ):
        parse_falsification(_raw(base, budget=3, corners=True), "cf.yaml", tmp_path)


def test_reduced_model_tpe_with_corners_resumes_to_the_same_bytes_and_reports_the_corners(
    base, tmp_path, monkeypatch
):
    """On the reduced model (real campaigns): the command flies the corners and TPE; killed and
    resumed it ends with the same bytes; falsify.md states the corner stage on its own line."""
    raw = _raw(base, budget=7, corners=True, batch=2)
    raw["requirements"] = {"elevator": {"over": "trace", "formula": "always(abs(u) <= 3000)", "scale": 1000}}
    f = write_yaml(tmp_path / "f.yaml", raw)
    out = tmp_path / "a"
    assert main(["falsify", str(f), "--out", str(out), "--workers", "1", "--quiet"]) == 0
    md = (out / "falsify.md").read_text()
    bad = sum(1 for p in (out / "cases").glob("c*.json") if json.loads(p.read_text())["robustness"] < 0)
    assert f"- corners: 4 flown, {bad} violate" in md and "The search proper (the optimiser) found" in md
    res = json.loads((out / "falsify.json").read_text())
    assert [r["method"] for r in res["rows"]] == ["corners"] * 4 + ["optimizer"] * 3
    assert res["optimizer"].startswith("tpe (seed 1, batches of 2")
    real = search.run_case
    calls = [0]

    def dies(*a):
        calls[0] += 1
        if calls[0] == 6:
            raise KeyboardInterrupt
        return real(*a)

    monkeypatch.setattr(search, "run_case", dies)
    b = tmp_path / "b"
    assert main(["falsify", str(f), "--out", str(b), "--workers", "1", "--quiet"]) == 130
    monkeypatch.setattr(search, "run_case", real)
    assert main(["falsify", "--resume", str(b), "--workers", "1", "--quiet"]) == 0
    for name in ["falsify.csv", "falsify.json", *sorted(p.name for p in (out / "cases").iterdir())]:
        sub = name if name.startswith("falsify") else f"cases/{name}"
        assert (b / sub).read_bytes() == (out / sub).read_bytes(), sub
    assert not math.isnan(
        yaml.safe_load((out / "cases" / "worst.yaml").read_text())["plant"]["params"]["M_delta"]
    )


def test_a_file_naming_no_method_flies_the_default_and_des_own_settings_stay_des(base, tmp_path):
    from ailc.commands.falsify.spec import DEFAULT_METHOD

    raw = _raw(base)
    del raw["optimizer"]
    spec = parse_falsification(raw, "cf.yaml", tmp_path)
    assert spec.optimizer.method == DEFAULT_METHOD == "tpe" and not spec.optimizer.corners
    assert spec.optimizer.text() == "tpe (seed 0, batches of 4, 4 uniform first)"
    raw["optimizer"] = {"seed": 2, "init": "corners", "popsize": 6}  # a file from before the samplers
    o = parse_falsification(raw, "cf.yaml", tmp_path).optimizer
    assert o.text() == "differential_evolution (seed 2, population 6 per key, initial: corners)"


def test_gp_starts_from_its_seeds_sobol_points_then_follows_the_model(base, tmp_path, monkeypatch):
    """The Gaussian process's first ``startup`` points are the scrambled Sobol sequence of its seed,
    each key its own coordinate (one stream for every key would put them on the diagonal); after
    them, points of the model (not the sequence's next)."""
    import numpy as np
    import scipy.stats.qmc as qmc

    s = _search(base, tmp_path, monkeypatch, method="gp", seed=5, budget=8, startup=4)
    sobol = qmc.Sobol(2, scramble=True, rng=np.random.default_rng([5, 0])).random(8)
    assert [r["x"] for r in s.rows[:4]] == [list(p) for p in sobol[:4]]
    assert all(x[0] != x[1] for x in (r["x"] for r in s.rows))
    assert all(r["x"] != list(p) for r, p in zip(s.rows[4:], sobol[4:]))
    spec = parse_falsification(_raw(base, method="gp", seed=5, startup=4), "cf.yaml", tmp_path)
    assert spec.optimizer.text() == "gp (seed 5, batches of 4, 4 Sobol first)"
