"""``ailc baselines --tune``: the same optimiser, budget and objective for every controller; the
default is evaluation 1 (so tuned is never worse), a candidate outside the travel is never
chosen, the same seed gives the same bytes, a bad budget is one line, exit 2."""

import copy
import dataclasses
import json

import pytest
from conftest import write_yaml
from support import check_gfm

from ailc.batch.designs import baseline_scenarios, plant_facts
from ailc.batch.runner import make_runner
from ailc.cli import main
from ailc.commands.baselines.tuning import PENALTY, knobs_of, run_tuning, tune, write_tuning
from ailc.scenario.file import parse_scenario


def _tiny(small):
    s = copy.deepcopy(small)
    s["time"] = {"T": 1.5, "dt": 0.005}
    s["trials"] = 2
    return s


@pytest.fixture
def lqr_case(small, tmp_path):
    own = parse_scenario(_tiny(small), str(tmp_path / "s.yaml"))
    facts = plant_facts(own)
    return baseline_scenarios(own, ["ailc", "lqr"], facts), facts


def test_the_default_first_tuned_never_worse_and_the_travel_kept(lqr_case, tmp_path):
    scenarios, facts = lqr_case
    s = scenarios["lqr"]
    with make_runner(1) as runner:
        free = tune(s, facts, 5, runner)
        again = tune(s, facts, 5, runner)
        assert [dataclasses.asdict(e) for e in free.evaluations] == [
            dataclasses.asdict(e) for e in again.evaluations
        ]  # the seed's
        assert len(free.evaluations) == 5
        d = free.default
        assert d.eval == "e0001" and d.values == {k.name: k.default for k in knobs_of(s, facts)}
        assert d.feasible and free.best.energy <= d.energy and free.best.rms_last <= d.rms_last
        assert free.best is not d  # (5 candidates on the LQR: one beats Bryson's)
        # a travel just below the free optimum's max|u| makes it infeasible: never chosen
        limit = 0.999 * free.best.max_abs_u
        assert any(e.max_abs_u < limit for e in free.evaluations)
        kept = tune(s, dataclasses.replace(facts, u_range=(-limit, limit)), 5, runner)
    out = {e.eval: e for e in kept.evaluations}
    assert not out[free.best.eval].feasible and "beyond the travel" in out[free.best.eval].why
    assert out[free.best.eval].energy >= PENALTY
    assert kept.best.feasible and kept.best.max_abs_u <= limit and kept.best.eval != free.best.eval
    assert all(e.feasible == (e.max_abs_u <= limit) for e in kept.evaluations)
    assert free.scenarios.keys() == {e.eval for e in free.evaluations}  # (every design flew)
    assert list(tmp_path.iterdir()) == []  # in memory: nothing written


def test_same_seed_same_bytes_and_the_report(lqr_case, tmp_path):
    scenarios, facts = lqr_case
    pid = {"pid": baseline_scenarios(scenarios["ailc"], ["ailc", "pid"], facts)["pid"]}
    for d in ("a", "b"):
        write_tuning(tmp_path / d, run_tuning(pid, facts, 4, workers=1))
    a = (tmp_path / "a" / "tuning.json").read_bytes()
    assert a == (tmp_path / "b" / "tuning.json").read_bytes()
    assert (tmp_path / "a" / "tuning.md").read_bytes() == (tmp_path / "b" / "tuning.md").read_bytes()
    s = json.loads(a)
    t = s["tuning"]["pid"]
    assert s["budget"] == 4 and s["seed"] == 0 and len(t["evaluations"]) == 4
    assert [k["name"] for k in t["knobs"]] == ["crossover"]
    md = (tmp_path / "a" / "tuning.md").read_text()
    assert check_gfm(md) >= 3 and "**Budget**: 4 campaigns per controller" in md and "seed 0" in md
    assert "[default / 4, default x 4]" in md and "crossover" in md


def test_tune_through_the_command(small, chdir_tmp, capsys):
    f = write_yaml(chdir_tmp / "s.yaml", _tiny(small))
    assert main(
        [
            "baselines",
            str(f),
            "--out",
            "a",
            "--controllers",
            "pid",
            "--tune",
            "5",
            "--workers",
            "1",
            "--quiet",
        ]
    ) in (0, 1)
    s = json.loads((chdir_tmp / "a" / "tuning.json").read_text())
    assert s["controllers"] == ["ailc", "pid"] and s["budget"] == 5
    assert [k["name"] for k in s["tuning"]["ailc"]["knobs"]] == ["c1", "c2", "c3", "adaptation"]
    for t in s["tuning"].values():
        assert len(t["evaluations"]) == 5 and t["evaluations"][0]["x"] == [0.5] * len(t["knobs"])
    assert (chdir_tmp / "a" / "baselines.md").is_file() and (chdir_tmp / "a" / "tuning.md").is_file()


@pytest.mark.parametrize(
    "value, expect",
    [
        ("0", "--tune: 0 is outside [1, 10000]"),
        ("-3", "--tune: '-3' is not a whole number"),
        ("2.5", "--tune: '2.5' is not a whole number"),
        ("ten", "--tune: 'ten' is not a whole number"),
    ],
)
def test_a_bad_budget_is_one_line_exit_2(small, chdir_tmp, capsys, value, expect):
    f = write_yaml(chdir_tmp / "s.yaml", small)
    assert main(["baselines", str(f), "--out", "a", "--quiet", "--tune", value]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and expect in err, err
    assert not (chdir_tmp / "a").exists()


def test_an_interrupt_in_the_tuning_leaves_nothing(small, chdir_tmp, capsys, monkeypatch):
    import ailc.commands.baselines.tuning

    def stop(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(ailc.commands.baselines.tuning, "tune", stop)
    f = write_yaml(chdir_tmp / "s.yaml", _tiny(small))
    assert (
        main(
            [
                "baselines",
                str(f),
                "--out",
                "a",
                "--controllers",
                "pid",
                "--tune",
                "3",
                "--workers",
                "1",
                "--quiet",
            ]
        )
        == 130
    )
    assert "nothing in a was changed" in capsys.readouterr().err
    assert not (chdir_tmp / "a").exists() and not list(chdir_tmp.glob("a*"))
