"""Issue 29: README.md's worked example of the Python API runs as written (the first ``python``
code block of its section "From Python"), in a fresh folder, and every line prints."""

from __future__ import annotations

import contextlib
import io
import re

from conftest import REPO


def _example() -> str:
    text = (REPO / "README.md").read_text()
    section = text[text.index("\n## From Python\n") :]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


def test_the_readmes_api_example_runs(chdir_tmp):
    code = _example()
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, "README.md (From Python)", "exec"), {})
    printed = out.getvalue()
    assert printed.startswith("RunResult('paper_tuned': 5 of 5 trials, completed; learning bar ")
    assert "('t', 'gamma', 'alpha', 'q') rad/s" in printed and " rad over 0.999 s" in printed
    assert re.search(r"^\d+ figures;", printed, re.M)
    assert list(chdir_tmp.iterdir()) == []  # in memory: nothing written


def test_the_package_front_offers_every_command_as_a_function():
    import ailc

    assert {"run", "open_run", "load", "RunResult", "AUTO", "__version__"} <= set(dir(ailc))
    assert ailc.run.__module__ == "ailc.commands.run" and ailc.RunResult.__module__ == "ailc.commands.run"
