"""The documentation: the site builds with ``mkdocs build --strict`` (every page in the nav, every
link and heading it links to there, every module the API reference names readable), offline,
and the README's links reach the files and headings they name."""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import REPO

#: what the site is built with (pyproject.toml's `docs` extra)
BUILDERS = {
    "mkdocs": "mkdocs",
    "material": "mkdocs-material",
    "mkdocstrings_handlers.python": "mkdocstrings[python]",
}


def _missing() -> list[str]:
    out = []
    for module, dist in BUILDERS.items():
        try:
            found = importlib.util.find_spec(module) is not None
        except ModuleNotFoundError:  # its parent package is not there
            found = False
        if not found:
            out.append(dist)
    return out


def test_the_site_builds_strictly(tmp_path):
    missing = _missing()
    if missing:
        pytest.skip(f"{', '.join(missing)} not installed: pip install -e '.[docs]' to build the site")
    site = tmp_path / "site"
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}
    done = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--quiet", "-f", str(REPO / "mkdocs.yml")]
        + ["-d", str(site)],
        cwd=tmp_path,  # not the repository: every path of mkdocs.yml is its own folder's
        env=env,
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    assert (site / "findings" / "index.html").is_file() and (site / "scenarios" / "index.html").is_file()
    api = (site / "reference" / "commands" / "index.html").read_text()
    assert 'id="ailc.commands.run.run"' in api and ":class:" not in api  # read, and its roles shown as code


def _slug(heading: str) -> str:
    """A heading's anchor as GitHub (and MkDocs, for these headings) makes it."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def _anchors(path: Path) -> set[str]:
    text = re.sub(r"```.*?```", "", path.read_text(), flags=re.S)
    return {_slug(m.group(1)) for m in re.finditer(r"^#+ (.*)$", text, re.M)}


def test_the_readmes_links_reach_their_files_and_headings():
    broken = []
    for m in re.finditer(r"\]\(([^)#\s]+)(?:#([^)\s]+))?\)", (REPO / "README.md").read_text()):
        target, anchor = m.groups()
        if "://" in target:
            continue
        path = REPO / target
        if not path.exists():
            broken.append(target)
        elif anchor and anchor not in _anchors(path):
            broken.append(f"{target}#{anchor}")
    assert not broken, broken
