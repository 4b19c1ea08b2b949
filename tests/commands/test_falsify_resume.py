"""``ailc falsify --resume`` on a damaged or foreign falsification folder (issue 36): everything it
reads is read and checked first (the plan, every evaluation's record and scenario, the worst case's
scenario), so a damaged record is one line, exit 2, and nothing in the folder is removed or written,
the finished search's ``worst/`` run folder included; where the tool keeps its own folders
(``cases/``, ``worst/``) a symbolic link is refused, never written through. The first cases of each
table are the issue's; the others are new cases of the same class."""

import copy
import json
import os
import shutil

import pytest
from conftest import write_yaml
from support import one_line_error, snapshot

from ailc.cli import main


@pytest.fixture(scope="module")
def finished(small_module, tmp_path_factory):
    d = tmp_path_factory.mktemp("falsify")
    raw = copy.deepcopy(small_module)
    raw["trials"], raw["time"], raw["traces"] = 2, {"T": 0.5, "dt": 0.001}, {"keep": []}
    base = write_yaml(d / "base.yaml", raw)
    spec = {
        "name": "t",
        "base": str(base),
        "keys": {"plant.params.M_delta": {"uniform": [0.5, 2.5]}, "controller.c2": {"choice": [2, 3]}},
        "requirements": {"learned": {"over": "trials", "at": "last", "formula": "always(max_abs_z1 <= 0.2)"}},
        "optimizer": {"method": "differential_evolution", "seed": 4, "popsize": 2, "init": "latinhypercube"},
        "budget": 4,
        "compare": "none",
    }
    f = write_yaml(d / "f.yaml", spec)
    with pytest.MonkeyPatch.context() as mp:
        for where in ("ailc.reports.run", "ailc.commands.falsify.report"):
            mp.setattr(f"{where}.write_figures", lambda out, figures: {}, raising=False)
        assert main(["falsify", str(f), "--out", str(d / "F"), "--workers", "1", "--quiet"]) == 0
    return d / "F"


@pytest.fixture(scope="module")
def small_module():
    from conftest import SMALL

    return copy.deepcopy(SMALL)


def _json_edit(change):
    def edit(p):
        p.write_text(json.dumps(change(json.loads(p.read_text()))))

    return edit


def _fifo(p):
    p.unlink()
    os.mkfifo(p)


def _worst_eval(folder):
    return json.loads((folder / "falsify.json").read_text())["summary"]["worst"]["eval"]


DAMAGE = {
    "e0003.json a list": ("cases/e0003.json", lambda p: p.write_text("[1, 2]")),
    "e0003.json without method": ("cases/e0003.json", _json_edit(lambda d: d.pop("method") and d)),
    "plan with an extra option": (
        "falsify_plan.json",
        _json_edit(lambda d: {**d, "options": {**d["options"], "workers": 3}}),
    ),
    "plan text: 5": ("falsify_plan.json", _json_edit(lambda d: {**d, "text": 5})),
    "plan without base_dir": ("falsify_plan.json", _json_edit(lambda d: d.pop("base_dir") and d)),
    "worst case's yaml not text": ("WORST", lambda p: p.write_bytes(b"\xff\xfe\x00garbage")),
    # new cases
    "e0002.json a FIFO": ("cases/e0002.json", _fifo),
    "e0001.json x off the cube": ("cases/e0001.json", _json_edit(lambda d: {**d, "x": [0.5, 7.0]})),
    "e0001.json x of one coordinate": ("cases/e0001.json", _json_edit(lambda d: {**d, "x": [0.5]})),
    "e0002.json of another evaluation": ("cases/e0002.json", _json_edit(lambda d: {**d, "eval": "e0009"})),
    "plan of another kind": ("falsify_plan.json", _json_edit(lambda d: {**d, "kind": "sweep"})),
    "plan budget a word": (
        "falsify_plan.json",
        _json_edit(lambda d: {**d, "options": {**d["options"], "budget": "many"}}),
    ),
    "plan text not YAML": ("falsify_plan.json", _json_edit(lambda d: {**d, "text": "keys: [unclosed"})),
    "a case's yaml a FIFO": ("cases/e0001.yaml", _fifo),
}


@pytest.mark.parametrize("case", list(DAMAGE))
def test_a_damaged_falsification_folder_is_refused_in_one_line_before_anything_changes(
    case, finished, tmp_path, capsys
):
    d = tmp_path / "F"
    shutil.copytree(finished, d)
    name, damage = DAMAGE[case]
    damage(d / (f"cases/{_worst_eval(finished)}.yaml" if name == "WORST" else name))
    before = snapshot(d)
    assert main(["falsify", "--resume", str(d), "--workers", "1", "--quiet"]) == 2
    one_line_error(capsys, str(d))
    assert snapshot(d) == before  # worst/ and every record as they were
    assert (d / "worst" / "summary.json").is_file()


@pytest.mark.parametrize("link", ["worst", "cases"])
def test_a_symlink_where_falsify_keeps_its_own_folder_is_refused_and_its_target_untouched(
    link, finished, tmp_path, capsys
):
    d = tmp_path / "F"
    shutil.copytree(finished, d)
    target = tmp_path / "elsewhere"
    shutil.move(d / link, target)
    (target / "mine.txt").write_text("a user's file")
    (d / link).symlink_to(target, target_is_directory=True)
    before, theirs = snapshot(d), snapshot(target)
    assert main(["falsify", "--resume", str(d), "--workers", "1", "--quiet"]) == 2
    one_line_error(capsys, f"{d / link}: a symbolic link")
    assert snapshot(d) == before and snapshot(target) == theirs


def test_an_undamaged_finished_folder_still_resumes(finished, tmp_path):
    d = tmp_path / "F"
    shutil.copytree(finished, d)
    before = (d / "falsify.json").read_bytes()
    assert main(["falsify", "--resume", str(d), "--workers", "1", "--quiet"]) == 0
    assert (d / "falsify.json").read_bytes() == before and (d / "worst" / "summary.json").is_file()
