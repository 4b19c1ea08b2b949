"""A griffe extension for the API reference (mkdocs.yml loads it): the docstrings are written
with Sphinx's inline roles (``:mod:`ailc.core```, ``:class:`~ailc.flying.results.Trace```) and
``::`` before an example, which Markdown would print as they are. Each role becomes code with
the name Sphinx would show, and ``::`` a colon; nothing else of the text changes. (Not a
cross-reference: a target the reference does not render would fail the strict build.)"""

from __future__ import annotations

import re

import griffe

#: ``:role:`target``` (or ``:py:role:``), the target possibly ``~a.b``, ``.b`` or ``text <a.b>``
ROLE = re.compile(r":(?:py:)?[a-z]+:`([^`]+)`")


def _shown(target: str) -> str:
    """The name Sphinx shows for a role's target."""
    titled = re.fullmatch(r"(.+?)\s*<[^>]+>", target)
    if titled:
        return titled.group(1)
    if target.startswith("~"):
        return target[1:].rpartition(".")[2]
    return target.lstrip(".!")


def markdown_of(text: str) -> str:
    """``text`` with its Sphinx roles as code and a paragraph's closing ``::`` as ``:``."""
    text = ROLE.sub(lambda m: f"`{_shown(m.group(1))}`", text)
    return re.sub(r"(\S)::$", r"\1:", text, flags=re.M)


class SphinxRoles(griffe.Extension):
    """Rewrites every docstring as it is loaded (:func:`markdown_of`)."""

    def on_instance(self, *, obj: griffe.Object, **kwargs) -> None:
        if obj.docstring is not None:
            obj.docstring.value = markdown_of(obj.docstring.value)
