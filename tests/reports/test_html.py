"""Issue 34: report.html beside every folder's document, built from the folder's files.

Each kind's folder (tests/reports/conftest.py: tiny reduced-model campaigns) has its page, written
once where the folder was finished; ``ailc report FOLDER`` writes the same bytes again; the page is
self-contained (plotly.js inlined once, nothing fetched) and readable without JavaScript (its
tables are HTML, its figures fall back to their PNGs); and its numbers are report.md's: both
documents are parsed and their verdict and table values compared."""

from __future__ import annotations

import html
import math
import re
from html.parser import HTMLParser
from pathlib import Path

import pytest
from html_support import folders

import ailc
from ailc.cli import main
from ailc.core.errors import AILCError
from ailc.reports.html import HTML_NAME, VIEWS, render_folder
from ailc.reports.html.page import Page, Plot, Section, Table, plotly_js, render

KINDS = ("run", "diff", "sweep", "falsify", "compare", "baselines", "probability", "probability_form")


@pytest.fixture(scope="module")
def html_folders(tmp_path_factory):
    return folders(tmp_path_factory)


class _Tables(HTMLParser):
    """Every <table> of a page: id -> rows of cell texts (the header row first), id -> rows of the
    cells' full values (``data-v``; None for a cell without); and the links."""

    def __init__(self):
        super().__init__()
        self.tables: dict[str, list[list[str]]] = {}
        self.values: dict[str, list[list[float | None]]] = {}
        self._values: list[list[float | None]] | None = None
        self.links: list[str] = []
        self._rows: list[list[str]] | None = None
        self._cell: list[str] | None = None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "table":
            name = a.get("id") or f"table{len(self.tables)}"
            self._rows = self.tables.setdefault(name, [])
            self._values = self.values.setdefault(name, [])
        elif tag == "tr" and self._rows is not None and self._values is not None:
            self._rows.append([])
            self._values.append([])
        elif tag in ("td", "th") and self._rows is not None and self._values is not None:
            self._cell = []
            self._values[-1].append(float(a["data-v"]) if a.get("data-v") else None)
        elif tag == "a":
            self.links.append(a.get("href", ""))

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell is not None and self._rows is not None:
            self._rows[-1].append("".join(self._cell).strip())
            self._cell = None
        elif tag == "table":
            self._rows = self._values = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell.append(data)


def tables(page: str) -> _Tables:
    p = _Tables()
    p.feed(page)
    return p


def md_table(text: str, header_starts: str) -> list[list[str]]:
    """The rows (cells, ``\\|`` unescaped) of the Markdown table whose header starts so."""
    lines = text.splitlines()
    i = next(n for n, line in enumerate(lines) if line.startswith(header_starts))
    rows = []
    for line in lines[i + 2 :]:
        if not line.startswith("|"):
            break
        cells = re.split(r"(?<!\\)\|", line.strip()[1:-1])
        rows.append([c.strip().replace("\\|", "|") for c in cells])
    return rows


def same_number(a: str, b: str) -> bool:
    """Two cells show the same value: equal text, or equal numbers to the fewer digits shown."""
    if a == b:
        return True
    try:
        x, y = float(a), float(b)
    except ValueError:
        return False
    return math.isclose(x, y, rel_tol=5e-4, abs_tol=1e-12)


def page_of(folder: Path) -> str:
    return (folder / HTML_NAME).read_text()


# --- every kind has its page, once, and ailc report writes the same bytes -----------------------------


@pytest.mark.parametrize("kind", KINDS)
def test_every_kind_has_its_page_and_ailc_report_writes_the_same_bytes(html_folders, kind):
    folder = html_folders[kind]
    first = (folder / HTML_NAME).read_bytes()
    assert first.startswith(b'<!DOCTYPE html>\n<html lang="en">')
    others = {p.name: p.read_bytes() for p in folder.iterdir() if p.is_file() and p.name != HTML_NAME}
    result = ailc.report(folder)
    assert result.path == folder / HTML_NAME and result.of == {
        "run2": "run",
        "probability_form": "probability",
    }.get(kind, kind)
    assert (folder / HTML_NAME).read_bytes() == first  # deterministic, and the same code
    assert result.size == len(first)
    assert {p.name: p.read_bytes() for p in folder.iterdir() if p.is_file() and p.name != HTML_NAME} == others


@pytest.mark.parametrize("kind", ["run", "sweep", "baselines"])
def test_equal_results_give_equal_pages_whenever_and_however_fast_they_were_made(
    html_folders, tmp_path, kind
):
    """A page leaves out the date and the wall times (report.md holds them): two equal campaigns,
    flown at different times, give the same report.html."""
    import json
    import shutil

    folder = tmp_path / kind
    shutil.copytree(html_folders[kind], folder)
    name = {"run": "summary.json", "sweep": "sweep.json", "baselines": "baselines.json"}[kind]
    summary = json.loads((folder / name).read_text())
    summary["timing"] = {"wall_s": 12345.0}
    if "provenance" in summary:
        summary["provenance"]["date"] = "1999-01-01T00:00:00+00:00"
    (folder / name).write_text(json.dumps(summary))
    assert render_folder(folder) == page_of(html_folders[kind])


def test_the_run_folders_inside_have_their_pages(html_folders):
    sweep, falsify, compare = html_folders["sweep"], html_folders["falsify"], html_folders["compare"]
    kept = [p for p in (sweep / "runs").iterdir()]
    assert len(kept) == 1 and (kept[0] / HTML_NAME).is_file()
    assert (falsify / "worst" / HTML_NAME).is_file()
    assert (compare / "reduced" / HTML_NAME).is_file() and (compare / "jsbsim" / HTML_NAME).is_file()
    links = tables(page_of(sweep)).links
    assert f"runs/{kept[0].name}/report.html" in links  # the worst-case table links its run


def test_each_folder_gets_its_page_exactly_once(tmp_path, monkeypatch, small, no_figures):
    """The hooks (write_run_report, write_folder, the sweep's) each write a page where a folder is
    finished, and no folder twice: counted by the folder kind and the files beside the page."""
    from conftest import write_yaml

    import ailc.reports.html as html

    written: list[tuple[str, str]] = []
    real = html.render_folder

    def counted(folder, kind=None):
        written.append((kind or "", Path(folder).name))
        return real(folder, kind)

    monkeypatch.setattr(html, "render_folder", counted)
    monkeypatch.chdir(tmp_path)
    small.update(trials=2, time={"T": 0.5, "dt": 0.001}, traces={"keep": []})
    base = write_yaml(tmp_path / "b.yaml", small)
    ailc.run(base, out=tmp_path / "r", explain_budget=0)
    assert [k for k, _ in written] == ["run"]
    written.clear()
    sw = {"name": "t", "base": str(base), "grid": {"controller.c1": [20, 23]}, "keep": "all"}
    ailc.sweep(write_yaml(tmp_path / "s.yaml", sw), workers=1, out=tmp_path / "s")
    assert sorted(k for k, _ in written) == ["run", "run", "sweep"]
    written.clear()
    res = ailc.run(base, explain_budget=0)  # in memory: nothing written, then saved: one page
    assert written == []
    res.save(tmp_path / "r2")
    assert [k for k, _ in written] == ["run"] and (tmp_path / "r2" / HTML_NAME).is_file()


def test_a_page_that_cannot_be_built_costs_the_folder_nothing(tmp_path, monkeypatch, small, capsys):
    """A view's slip leaves the results and says, in one line, how to write the page later."""
    from conftest import write_yaml

    import ailc.reports.html as html

    def broken(folder, kind=None):
        raise KeyError("rows")

    monkeypatch.setattr(html, "render_folder", broken)
    small.update(trials=1, time={"T": 0.2, "dt": 0.001}, traces={"keep": []})
    f = write_yaml(tmp_path / "s.yaml", small)
    monkeypatch.chdir(tmp_path)
    assert main(["run", str(f), "--out", "r", "--quiet", "--explain-budget", "0"]) == 0
    err = capsys.readouterr().err
    assert (tmp_path / "r" / "report.md").is_file() and not (tmp_path / "r" / HTML_NAME).exists()
    assert (
        err.count("\n") == 1
        and "r/report.html not written (KeyError: 'rows'); write it with: ailc report r" in err
    )


# --- self-contained, deterministic, readable without JavaScript --------------------------------------


@pytest.mark.parametrize("kind", KINDS)
def test_the_page_fetches_nothing_and_inlines_plotly_once(html_folders, kind):
    page = page_of(html_folders[kind])
    js = plotly_js()
    figures = 'class="plot"' in page
    assert page.count(js) == (1 if figures else 0)
    own = page.replace(js, "")  # (plotly.js names URLs it never fetches here: its logo's link)
    assert "<script src" not in own and "<link" not in own and "@import" not in own and "url(" not in own
    assert not re.search(r'(src|href)="(https?:)?//', own) and "MathJax" not in own
    assert own.count("<script>") == (2 if figures else 1)


@pytest.mark.parametrize("kind", ["run", "sweep", "falsify", "probability"])
def test_every_figure_falls_back_to_its_png_or_says_it_needs_javascript(html_folders, kind):
    folder = html_folders[kind]
    page = page_of(folder)
    divs = re.findall(
        r'<div id="([^"]+)" class="plot" role="img" aria-label="([^"]+)"></div><noscript>(.*?)</noscript>',
        page,
    )
    assert divs and len(divs) == page.count('class="plot"')
    for _, label, fallback in divs:
        assert label  # an accessible name
        src = re.search(r'<img src="([^"]+)"', fallback)
        assert (src and (folder / src.group(1)).is_file()) or "needs JavaScript" in fallback
    assert any("<img" in f for _, _, f in divs)


def test_a_figure_id_is_unique_on_a_page():
    p = Plot("same", "a", [], {})
    with pytest.raises(ValueError, match="share a div id"):
        render(Page("t", sections=(Section("s", (p, p)),)))


def test_a_table_cell_is_escaped_and_sorts_by_its_full_value():
    page = render(
        Page("t", sections=(Section("s", (Table(("a<b",), (("<x>",), (0.123456789,)), sortable=True),)),))
    )
    assert "&lt;x&gt;" in page and "a&lt;b" in page and 'data-v="0.123456789"' in page and ">0.1235<" in page


# --- the same numbers as report.md ----------------------------------------------------------------

_MARK = {
    "OK": "yes",
    "**NO**": "no",
    "**PARTLY**": "partly",
    "n/a": "n/a",
    "**UNDETERMINED**": "undetermined",
}


def test_the_run_pages_verdicts_and_trials_are_report_mds(html_folders):
    folder = html_folders["run"]
    md = (folder / "report.md").read_text()
    t = tables(page_of(folder)).tables
    verdicts = {r[0]: (r[1], r[2]) for r in t["verdicts"][1:]}
    listed = re.findall(
        r"^- (OK|\*\*NO\*\*|\*\*PARTLY\*\*|n/a|\*\*UNDETERMINED\*\*) \((\w+)\): (.*)$", md, re.M
    )
    assert len(listed) == len(verdicts) >= 8
    for mark, key, text in listed:
        assert verdicts[key] == (_MARK[mark], text), key
    bar = re.search(r"\*\*Learning bar\*\* \((.*)\): \*\*(.*)\*\*\.", md)
    assert f"Learning bar ({bar.group(1)}): {bar.group(2)}." in html.unescape(page_of(folder))
    md_rows = md_table(md, "| trial |")
    md_header = next(line for line in md.splitlines() if line.startswith("| trial |"))
    cols = [c.strip() for c in md_header.strip()[1:-1].split("|")]
    html_rows = t["trials"]
    html_cols = html_rows[0]
    by_trial = {r[0]: dict(zip(html_cols, r)) for r in html_rows[1:]}
    assert len(md_rows) == 3 and len(by_trial) == 3
    for r in md_rows:
        for c, v in zip(cols, r):
            assert same_number(v, by_trial[r[0]][c]), (r[0], c, v, by_trial[r[0]][c])


def test_the_sweep_pages_worst_cases_are_sweep_mds(html_folders):
    folder = html_folders["sweep"]
    md = (folder / "sweep.md").read_text()
    md_rows = md_table(md, "| case |")
    md_header = next(line for line in md.splitlines() if line.startswith("| case |"))
    cols = [c.strip() for c in md_header.strip()[1:-1].split("|")][:-1]  # (not "why")
    worst = tables(page_of(folder)).tables["worst"]
    html_cols = worst[0]
    assert len(md_rows) == len(worst) - 1 == 4
    for m, h in zip(md_rows, worst[1:]):  # the same cases, in the same order
        row = dict(zip(html_cols, h))
        for c, v in zip(cols, m):
            assert same_number(v, row[c]), (c, v, row[c])
    assert re.search(r"\*\*(\d+) of (\d+) cases pass\.\*\*", md).group(0).strip("*") in html.unescape(
        page_of(folder)
    )


def test_the_falsification_pages_comparison_is_falsify_mds(html_folders):
    folder = html_folders["falsify"]
    md = (folder / "falsify.md").read_text()
    md_rows = {r[0]: r for r in md_table(md, "| method |")}
    md_header = next(line for line in md.splitlines() if line.startswith("| method |"))
    md_cols = [c.strip() for c in md_header.strip()[1:-1].split("|")]
    methods = tables(page_of(folder)).tables["methods"]
    assert len(methods) - 1 == len(md_rows) == 2
    for h in methods[1:]:
        row = dict(zip(methods[0], h))
        m = dict(zip(md_cols, md_rows[row["method"]]))
        assert row["evaluations"] == m["evaluations"] and row["violations"] == m["violations"]
        assert same_number(row["lowest robustness"], m["lowest robustness"])


def test_the_comparison_shows_both_sides_verdicts(html_folders):
    folder = html_folders["compare"]
    t = tables(page_of(folder)).tables["verdicts"]
    import json

    for i, side in enumerate(("reduced", "jsbsim"), 1):
        findings = json.loads((folder / side / "summary.json").read_text())["diagnosis"]["findings"]
        assert {r[0]: r[i] for r in t[1:]} == {f["key"]: f["verdict"] for f in findings}


def agrees(shown: str, value: float) -> bool:
    """``shown`` (a number as a document prints it) is ``value`` rounded to the digits it shows."""
    m = re.fullmatch(r"-?\d+(?:\.(\d+))?(?:e([+-]?\d+))?", shown.strip())
    assert m, shown
    last = int(m.group(2) or 0) - len(m.group(1) or "")
    return abs(float(shown) - value) <= 0.5 * 10.0**last * (1 + 1e-9)


def _md_pairs(md: str, header_starts: str) -> list[list[str]]:
    return [[c.strip("`*") for c in r] for r in md_table(md, header_starts)]


def _same_table(md_rows: list[list[str]], text: list[list[str]], values: list[list[float | None]]):
    """report.md's rows and the page's (its header row left out): the same rows in the same order,
    each cell the same text or the page's full value rounded to the digits report.md shows."""
    assert len(md_rows) == len(text) - 1 >= 1
    for m, t, v in zip(md_rows, text[1:], values[1:]):
        for a, b, x in zip(m, t, v, strict=True):
            assert a == b or (x is not None and agrees(a, x)), (m, t)


@pytest.mark.parametrize("kind", ["probability", "probability_form"])
def test_the_probability_pages_numbers_are_probability_mds(html_folders, kind):
    import json

    folder = html_folders[kind]
    md = (folder / "probability.md").read_text()
    pj = json.loads((folder / "probability.json").read_text())
    page = page_of(folder)
    parsed = tables(page)
    t, v = parsed.tables, parsed.values
    text = html.unescape(page)
    statement = re.search(r"^\*\*(P\(violation\) = .*)\*\*$", md, re.M).group(1)
    assert f"<strong>{statement}</strong>" in text and statement == f"{pj['statement']}."
    # the estimate's table: probability.json's numbers, and the statement's are them rounded
    est = dict(zip(t["estimate"][0], v["estimate"][1]))
    est_text = dict(zip(t["estimate"][0], t["estimate"][1]))
    assert est["p_f"] == pj["p_f"] and [est["95% low"], est["95% high"]] == pj["ci95"]
    assert est["c.o.v."] == pj["cov"] and est["c.o.v. upper"] == pj["cov_upper"]
    assert est["campaigns"] == pj["campaigns"] and est["failures"] == pj["failures"]
    assert est_text["method"] == pj["method"] == ("subset" if kind == "probability" else "form_is")
    shown = re.match(r"P\(violation\) = (\S+) \(95%: (\S+) to ([^,]+), c\.o\.v\. ([^)]+)\)", statement)
    for s, x in zip(shown.groups(), (est["p_f"], est["95% low"], est["95% high"], est["c.o.v."])):
        assert agrees(s, x), (s, x)
    assert f"{pj['campaigns']:,} campaigns" in statement
    flown = re.search(r"violations among the campaigns flown: ([\d,]+)", md).group(1)
    assert int(flown.replace(",", "")) == est["failures"] == pj["failures"] == len(pj["failing"]) > 0
    # the inputs, the most probable failure point, the importance: report.md's tables
    _same_table(_md_pairs(md, "| key | distribution |"), t["inputs"], v["inputs"])
    _same_table(_md_pairs(md, "| key | value |"), t["worst"], v["worst"])
    _same_table(_md_pairs(md, "| key | share |"), t["importance"], v["importance"])
    worst = re.search(r"is `(p\d+)`: robustness \*\*(\S+)\*\*", md)
    assert f"is {worst.group(1)}: robustness {worst.group(2)}, requirement elevator fails." in text
    assert "cases/worst.yaml" in parsed.links and (folder / "cases" / "worst.yaml").is_file()
    # the failing cases: those probability.json lists, each linking its scenario
    failing = t["failing"]
    assert sorted(r[0] for r in failing[1:]) == sorted(pj["failing"])
    rob = failing[0].index("robustness")
    assert all(r[rob] < 0 for r in v["failing"][1:])
    assert [r[rob] for r in v["failing"][1:]] == sorted(r[rob] for r in v["failing"][1:])
    assert all(
        f"cases/{c}.yaml" in parsed.links and (folder / "cases" / f"{c}.yaml").is_file()
        for c in pj["failing"]
    )
    if kind == "probability":  # subset simulation: its levels, as report.md's
        assert "design" not in t and len(pj["levels"]) == 2
        _same_table(_md_pairs(md, "| level |"), t["levels"], v["levels"])
        assert v["levels"][-1][1] == 0.0  # the last threshold
    else:  # FORM: the reliability index and the design point
        assert "levels" not in t and pj["beta"] > 0
        _same_table(_md_pairs(md, "| key | design point |"), t["design"], v["design"])
        beta = re.search(r"beta = (\S+) \(FORM alone: P = Phi\(-beta\) = ([^)]+)\)", md).groups()
        got = re.search(r"beta = (\S+) \(FORM alone: P = Phi\(-beta\) = ([^)]+)\)", text).groups()
        for a, b, x in zip(beta, got, (pj["beta"], pj["form_p_f"])):
            assert agrees(a, x) and agrees(b, x), (a, b, x)


def test_the_probability_samples_are_every_campaign_by_stage(html_folders):
    """One trace per stage and outcome over the two most important inputs, every campaign once,
    the failing ones as crosses; a hover names its case."""
    from ailc.reports.html.probability import probability_view

    folder = html_folders["probability"]
    rows = (folder / "probability.csv").read_text().splitlines()[1:]
    plot = next(
        b
        for s in probability_view(folder).sections
        for b in s.blocks
        if getattr(b, "id", "") == "probability-samples"
    )
    cases = [t for t in plot.data if "customdata" in t]
    assert [t["name"].split(" (")[0] for t in cases] == [
        "level 1: holds",
        "level 1: violates",
        "level 2: holds",
        "level 2: violates",
    ]
    by_id = {r.split(",")[0]: r.split(",") for r in rows}
    seen = [c[0] for t in cases for c in t["customdata"]]
    assert sorted(seen) == sorted(by_id) and len(seen) == len(rows) == 40
    for t in cases:
        fails = t["marker"]["symbol"] == "x"
        for (case, robustness), x, y in zip(t["customdata"], t["x"], t["y"]):
            row = by_id[case]
            assert (float(row[4]) < 0) == fails and row[1] == t["legendgroup"]
            # x: the most important input (M_delta: the elevator's effectiveness), y: the other
            assert x == pytest.approx(float(row[2]), rel=1e-5) and y == pytest.approx(float(row[3]), rel=1e-5)
    assert plot.layout["xaxis"]["title"]["text"] == "plant.params.M_delta"
    assert "case %{customdata[0]}" in cases[0]["hovertemplate"]


# --- a kind without a view: the generic page ---------------------------------------------------------


def test_a_kind_without_a_view_gets_its_summary_as_tables_and_its_figures(html_folders):
    folder = html_folders["newer"]
    assert "newer" not in VIEWS
    r = ailc.report(folder)
    page = page_of(folder)
    assert r.of == "newer" and '<img src="newer_levels.png"' in page
    t = tables(page).tables
    flat = {row[0]: row[1] for tab in t.values() for row in tab[1:] if len(row) == 2}
    assert flat["probability"] == "0.0123" and flat["method"] == "subset simulation"
    levels = next(tab for tab in t.values() if tab[0] == ["level", "threshold", "p"])
    assert levels[1:] == [["1", "0.5", "0.1"], ["2", "0", "0.0123"]]
    assert render_folder(folder) == page


# --- ailc report: bad input is one line --------------------------------------------------------------


def test_ailc_report_refuses_what_is_not_an_ailc_folder(tmp_path, capsys):
    assert main(["report", str(tmp_path / "none")]) == 2
    assert "no such folder" in capsys.readouterr().err
    assert main(["report", str(tmp_path)]) == 2
    assert "not a folder of ailc" in capsys.readouterr().err
    with pytest.raises(AILCError, match="FOLDER: must not be empty"):
        ailc.report(" ")


def test_ailc_report_all_writes_the_pages_inside(html_folders, capsys):
    folder = html_folders["falsify"]
    assert main(["report", str(folder), "--all"]) == 0
    out = capsys.readouterr().out
    assert "falsify folder's page" in out and "1 run folders' pages" in out
