"""Issue 34: each kind's report.html opened in a real browser: Debian's Chromium (/usr/bin/chromium)
driven by Playwright's sync API, nothing downloaded (skipped, with the reason, where either is
missing; .ci/run installs Chromium). One browser and one tab for the module: every page is
opened once from ``file://`` and checked for no console error, every figure drawn (its plotly div
holds its SVG with the expected number of traces), no request but to ``file://``; on the sweep's
page a hover over a point names its case, the axis selectors redraw and the table sorts; on the
run's the trial selector switches the kept trace; on the probability's a hover over a failing
sample names its case and the failing cases' table sorts. (Each page with figures costs the parse of
plotly.js, 4.7 MB: about 10 s on the shared 2-core machine these were written on, at load 10.)
``AILC_SCREENSHOTS=DIR`` saves a screenshot of the run's and the sweep's pages there
(``AILC_SCREENSHOTS=shots pytest tests/reports/test_html_browser.py``)."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest
from html_support import folders

from ailc.reports.html import HTML_NAME, view_of
from ailc.reports.html.folder import folder_kind
from ailc.reports.html.page import Plot, Section

CHROMIUM = os.environ.get("AILC_CHROMIUM", "/usr/bin/chromium")
ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
KINDS = ("run", "sweep", "falsify", "compare", "baselines", "diff", "probability")


def _missing() -> str:
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "playwright is not installed (pip install playwright; no browser download needed)"
    if not (Path(CHROMIUM).is_file() or shutil.which("chromium")):
        return f"no Chromium at {CHROMIUM} (apt-get install chromium; or set AILC_CHROMIUM)"
    return ""


@pytest.fixture(scope="module")
def tab():
    """One headless Chromium and one tab for the module, with what each page logged: console
    errors and uncaught exceptions (``errors``) and every request's URL (``requests``)."""
    why = _missing()
    if why and os.environ.get("CI") == "true":  # (.ci/run installs both: there a skip would hide a failure)
        pytest.fail(f"browser tests cannot run in CI: {why}")
    if why:
        print(f"\nbrowser tests skipped: {why}")
        pytest.skip(why)
    from playwright.sync_api import sync_playwright

    exe = CHROMIUM if Path(CHROMIUM).is_file() else shutil.which("chromium")
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=exe, args=ARGS)
        page = browser.new_page(viewport={"width": 1280, "height": 900})
        page.errors, page.requests = [], []  # type: ignore[attr-defined]
        page.on("console", lambda m: page.errors.append(m.text) if m.type == "error" else None)
        page.on("pageerror", lambda e: page.errors.append(str(e)))
        page.on("request", lambda r: page.requests.append(r.url))
        yield page
        browser.close()


@pytest.fixture(scope="module")
def html_folders(tmp_path_factory):
    return folders(tmp_path_factory)


def _open(tab, folder: Path) -> None:
    tab.errors.clear()
    tab.requests.clear()
    tab.goto((folder / HTML_NAME).as_uri(), wait_until="load", timeout=120_000)


def _plots(folder: Path) -> dict[str, int]:
    """Each figure of the folder's page and its number of traces, as its view built it."""
    out: dict[str, int] = {}

    def walk(blocks):
        for b in blocks:
            if isinstance(b, Plot):
                out[b.id] = len(b.data)
            elif isinstance(b, Section):
                walk(b.blocks)

    walk(view_of(folder_kind(folder))(folder).sections)
    return out


@pytest.mark.parametrize("kind", KINDS)
def test_the_page_draws_every_figure_without_an_error_or_a_request(tab, html_folders, kind):
    folder = html_folders[kind]
    _open(tab, folder)
    expected = _plots(folder)
    drawn = tab.evaluate(
        "Array.from(document.querySelectorAll('div.plot')).map(d => [d.id, d.data ? d.data.length : -1,"
        " !!d.querySelector('.main-svg') || !!d.querySelector('canvas')])"
    )
    assert {i: n for i, n, _ in drawn} == expected
    assert all(svg for _, _, svg in drawn)
    assert tab.errors == []
    assert tab.requests and all(u.startswith(("file://", "data:", "blob:")) for u in tab.requests), (
        tab.requests
    )
    if kind == "run":  # the learning curve, the effort, the kept traces: 2 trials x 6 signals
        assert expected["run-learning"] == 2 and expected["run-effort"] == 2 and expected["run-traces"] == 12
    if kind == "probability":  # subset simulation's 2 levels, each holding and violating cases; the worst
        assert expected["probability-levels"] == 3 and expected["probability-samples"] == 5
    # the interactions, on the page just opened (each page costs the parse of plotly.js: seconds)
    INTERACTIONS.get(kind, lambda tab: None)(tab)
    assert tab.errors == []


def _sweep(tab) -> None:
    """A hover over a point names its case; the y selector redraws every trace from the page's
    data; the worst-case table sorts."""
    tab.locator("#sweep-scatter").scroll_into_view_if_needed()
    case, x, y = tab.evaluate(
        """() => {const d = document.getElementById('sweep-scatter'), b = d.getBoundingClientRect();
        const X = d._fullLayout.xaxis, Y = d._fullLayout.yaxis, t = d.data[0];
        return [t.customdata[0][0], b.left + X._offset + X.l2p(t.x[0]),
                b.top + Y._offset + Y.l2p(t.y[0])];}"""
    )
    tab.mouse.move(x, y)
    tab.wait_for_selector("#sweep-scatter .hovertext", timeout=10_000)
    assert f"case {case}" in tab.text_content("#sweep-scatter .hovertext")  # (an SVG text)
    tab.select_option("#sweep-y", "rms_ratio")
    ys = tab.evaluate("() => document.getElementById('sweep-scatter').data.map(t => t.y)")
    col = tab.evaluate("() => AILC_DATA.sweep.columns.rms_ratio")
    meta = tab.evaluate("() => document.getElementById('sweep-scatter').data.map(t => t.meta)")
    assert ys == [[col[i] for i in m] for m in meta]
    title = tab.evaluate("() => document.getElementById('sweep-scatter').layout.yaxis.title.text")
    assert title.startswith("learning ratio")
    # the worst-case table sorts by a column's full values
    tab.click("#worst th:nth-child(1)")
    first = tab.inner_text("#worst tbody tr:first-child td:first-child")
    tab.click("#worst th:nth-child(1)")
    assert tab.inner_text("#worst tbody tr:first-child td:first-child") != first
    _screenshot(tab, "sweep_report.png")


def _probability(tab) -> None:
    """A hover over a failing sample names its case; the failing cases' table sorts."""
    tab.locator("#probability-samples").scroll_into_view_if_needed()
    case, x, y = tab.evaluate(
        """() => {const d = document.getElementById('probability-samples'), b = d.getBoundingClientRect();
        const X = d._fullLayout.xaxis, Y = d._fullLayout.yaxis;
        const t = d.data.find(t => t.marker.symbol === 'x');
        return [t.customdata[0][0], b.left + X._offset + X.l2p(t.x[0]),
                b.top + Y._offset + Y.l2p(t.y[0])];}"""
    )
    assert case.startswith("p")
    tab.mouse.move(x, y)
    tab.wait_for_selector("#probability-samples .hovertext", timeout=10_000)
    assert f"case {case}" in tab.text_content("#probability-samples .hovertext")
    rob = "#failing tbody tr:first-child td:nth-child(5)"
    lowest = float(tab.inner_text(rob))
    tab.click("#failing th:nth-child(5)")  # robustness, highest first after lowest first
    tab.click("#failing th:nth-child(5)")
    assert float(tab.inner_text(rob)) > lowest


def _run(tab) -> None:
    """The trial selector shows the chosen kept trial's traces, hides the others."""
    visible = "() => document.getElementById('run-traces').data.map(t => t.visible)"
    before = tab.evaluate(visible)
    assert before == [False] * 6 + [True] * 6  # the last kept trial (3) first
    tab.select_option("#trace-trial", "1")
    assert tab.evaluate(visible) == [True] * 6 + [False] * 6
    tab.select_option("#trace-trial", "3")
    _screenshot(tab, "run_report.png")


def _screenshot(tab, name: str) -> None:
    where = os.environ.get("AILC_SCREENSHOTS")
    if where:
        Path(where).mkdir(parents=True, exist_ok=True)
        tab.screenshot(path=str(Path(where) / name), full_page=True)


#: what is tried on a kind's page once it is drawn
INTERACTIONS = {"sweep": _sweep, "run": _run, "probability": _probability}
