"""Issue 29: README.md's worked example of the Python API runs as written (the first ``python``
code block of its section "From Python"), in a fresh folder, and every line prints."""

from __future__ import annotations

import contextlib
import io
import re

from conftest import REPO


def _example() -> str:
    text = (REPO / "README.md").read_text()
    section = text[text.index("\n## From Python\n"):]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


def test_the_readmes_api_example_runs(chdir_tmp):
    code = _example()
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, "README.md (From Python)", "exec"), {})
    printed = out.getvalue()
    assert printed.startswith("CampaignResult('paper_tuned': 5 of 5 trials, completed; max|z1| 0.4712 ->")
    assert "('t', 'gamma', 'alpha', 'q') rad/s" in printed and " rad over 0.999 s" in printed
    assert re.search(r"^\d+ figures;", printed, re.M)
    assert list(chdir_tmp.iterdir()) == []           # in memory: nothing written


def test_the_api_names_stay_functions_when_the_modules_of_those_names_are_imported():
    import importlib

    import ailc

    for name in ("compare", "baselines", "sweep", "margins"):
        importlib.import_module(f"ailc.{name}")              # the command's module, as ailc NAME imports it
        assert callable(getattr(ailc, name)) and getattr(ailc, name).__module__ == "ailc.api", name
    assert {"run", "compare", "open_run", "Report", "__version__"} <= set(dir(ailc))
