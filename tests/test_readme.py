"""Issue 29: the worked example of the Python API runs as written (the first ``python`` code
block of docs/python.md, "From Python", where it moved from README.md), in a fresh folder, and
every line prints; so does the README's short one."""

from __future__ import annotations

import contextlib
import io
import re

from conftest import REPO


def _block(path: str) -> str:
    """The first ``python`` code block of the Markdown file ``path`` (relative to the repository)."""
    return re.search(r"```python\n(.*?)```", (REPO / path).read_text(), re.S).group(1)


def _run(path: str) -> str:
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(_block(path), f"{path} (its first python block)", "exec"), {})
    return out.getvalue()


def test_the_api_example_runs(chdir_tmp):
    printed = _run("docs/python.md")
    assert printed.startswith("RunResult('paper_tuned': 5 of 5 trials, completed; learning bar ")
    assert "('t', 'gamma', 'alpha', 'q') rad/s" in printed and " rad over 0.999 s" in printed
    assert re.search(r"^\d+ figures;", printed, re.M)
    assert list(chdir_tmp.iterdir()) == []  # in memory: nothing written


def test_the_readmes_short_example_runs(chdir_tmp):
    printed = _run("README.md")
    assert printed.strip() and "\n" not in printed.strip()  # the headline: one line
    assert (chdir_tmp / "runs" / "pt20" / "report.md").is_file()
    assert len((chdir_tmp / "runs" / "pt20" / "trials.csv").read_text().splitlines()) == 21


def test_the_package_front_offers_every_command_as_a_function():
    import ailc

    assert {"run", "open_run", "load", "RunResult", "AUTO", "__version__"} <= set(dir(ailc))
    assert ailc.run.__module__ == "ailc.commands.run" and ailc.RunResult.__module__ == "ailc.commands.run"
