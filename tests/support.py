"""What several test files share: the tiny campaign, its folder helpers, the GFM table check, a
scenario's warnings (plain functions, and fixtures that a test file imports to use)."""

from __future__ import annotations

import re

from conftest import same_result_files, write_yaml
from markdown_it import MarkdownIt

from ailc.cli import main
from ailc.flying.assembly import build_plant
from ailc.judging.advice import advice

GFM = MarkdownIt("commonmark").enable("table")
DELIMITER = re.compile(r"^\|(\s*:?-+:?\s*\|)+\s*$")


def snapshot(folder):
    """Every file under ``folder`` with its bytes (and every folder), to tell "unchanged"."""
    return {
        str(p.relative_to(folder)): (p.read_bytes() if p.is_file() else None)
        for p in sorted(folder.rglob("*"))
    }


def one_line_error(capsys, *expect):
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    for e in expect:
        assert e in err, err
    return err


def interrupt_at(monkeypatch, trial):
    """Ctrl-C right after trial ``trial``'s checkpoint (as a signal there would land)."""
    from ailc.core.progress import Progress

    original = Progress.__call__

    def call(self, k, K, row):
        if k == trial:
            raise KeyboardInterrupt
        return original(self, k, K, row)

    monkeypatch.setattr(Progress, "__call__", call)


def interrupted_run(cfg, folder, capsys, monkeypatch, trial):
    """``cfg`` written to ``folder``/s.yaml and run into ``folder``/D, Ctrl-C after ``trial``
    (exit 130, its output read away); returns the scenario file."""
    f = write_yaml(folder / "s.yaml", cfg)
    with monkeypatch.context() as m:
        interrupt_at(m, trial)
        assert main(["run", str(f), "--out", "D", "--quiet"]) == 130
    capsys.readouterr()
    return f


def same_results(a, b):
    """trials.csv and the kept traces byte-identical (the checkpoint's timing may differ)."""
    same_result_files(a, b, checkpoint=False)


def _cells(row: str, n: int) -> bool:
    """Whether ``row`` is a table row of exactly ``n`` cells (GFM: a header row needs as many
    cells as its delimiter row)."""
    return any(t.type == "table_open" for t in GFM.parse(row + "\n|" + "---|" * n + "\n"))


def check_gfm(text: str) -> int:
    """Assert that every table of ``text`` parses as a GFM table with rows of equal width; return
    how many tables it has."""
    tokens = GFM.parse(text)
    lines = text.splitlines()
    delimiters = [i for i, line in enumerate(lines) if DELIMITER.match(line)]
    tables = [i for i, t in enumerate(tokens) if t.type == "table_open"]
    found = sorted(tokens[i].map[0] + 1 for i in tables)
    assert found == delimiters, f"tables at lines {found}, delimiter rows at {delimiters}"
    for i in tables:
        start, end = tokens[i].map
        head = next(j for j in range(i, len(tokens)) if tokens[j].type == "thead_close")
        n = sum(1 for t in tokens[i:head] if t.type == "th_open")
        assert n == lines[start + 1].count("---"), lines[start]
        for row in lines[start + 2 : end]:
            assert _cells(row, n), f"a row of other than {n} cells: {row}"
    return len(tables)


def warnings_of(s):
    plant = build_plant(s, None)
    try:
        return advice(s, plant)
    finally:
        plant.close()
