"""Read-only mappings and lists: what a :class:`~ailc.scenario.file.Scenario` holds, so that every
command sees the scenario that was validated (a change goes through
:meth:`~ailc.scenario.file.Scenario.with_overrides`, validated again).

:func:`freeze` turns nested dicts and lists into :class:`FrozenDict` and :class:`FrozenList`
(subclasses of dict and list, so that json, YAML's safe dumper, numpy and ``==`` read them as
before); any change (``d[k] = v``, ``del``, ``update``, ``append``, ``+=``, ...) raises
:class:`ReadOnly`. ``copy.deepcopy`` of one and :func:`thaw` give plain, changeable dicts and
lists (one's own copy); pickling (a job sent to a worker) keeps them frozen.
"""

from __future__ import annotations

from typing import Any

import yaml

from ailc.core.errors import AILCError

__all__ = ["FrozenDict", "FrozenList", "ReadOnly", "freeze", "thaw"]


class ReadOnly(AILCError, TypeError):
    """A change to a scenario's validated data (a TypeError, as for any immutable object)."""


_WHY = "a scenario's data is read-only: change it with scenario.with_overrides({'dotted.key': value})"


def _refuse(self, *args, **kwargs):
    raise ReadOnly(_WHY)


class FrozenDict(dict):
    """A dict that refuses changes (:class:`ReadOnly`)."""

    __slots__ = ()
    __setitem__ = __delitem__ = _refuse
    clear = pop = popitem = setdefault = update = _refuse

    def __ior__(self, other):  # type: ignore[misc]
        raise ReadOnly(_WHY)

    def __reduce__(self):
        return (FrozenDict, (dict(self),))

    def __copy__(self):
        return self

    def __deepcopy__(self, memo):
        return thaw(self)

    def __hash__(self):  # (a dict's: none)
        raise TypeError("unhashable type: 'FrozenDict'")


class FrozenList(list):
    """A list that refuses changes (:class:`ReadOnly`)."""

    __slots__ = ()
    __setitem__ = __delitem__ = _refuse
    append = extend = insert = pop = remove = clear = sort = reverse = _refuse

    def __iadd__(self, other):  # type: ignore[misc]
        raise ReadOnly(_WHY)

    def __imul__(self, other):  # type: ignore[misc]
        raise ReadOnly(_WHY)

    def __reduce__(self):
        return (FrozenList, (list(self),))

    def __copy__(self):
        return self

    def __deepcopy__(self, memo):
        return thaw(self)

    def __hash__(self):
        raise TypeError("unhashable type: 'FrozenList'")


def freeze(obj: Any) -> Any:
    """``obj`` with every dict and list in it read-only (what tuples hold too)."""
    if isinstance(obj, FrozenDict | FrozenList):
        return obj
    if isinstance(obj, dict):
        return FrozenDict({k: freeze(v) for k, v in obj.items()})
    if isinstance(obj, list):
        return FrozenList(freeze(v) for v in obj)
    if isinstance(obj, tuple) and not hasattr(obj, "_fields"):
        return tuple(freeze(v) for v in obj)
    return obj


def thaw(obj: Any) -> Any:
    """A plain, changeable copy of ``obj`` (dicts and lists copied all the way down)."""
    if isinstance(obj, dict):
        return {k: thaw(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [thaw(v) for v in obj]
    return obj


# YAML's safe dumper writes them as the dicts and lists they are (a run folder's scenario.yaml)
yaml.SafeDumper.add_representer(FrozenDict, yaml.SafeDumper.represent_dict)
yaml.SafeDumper.add_representer(FrozenList, yaml.SafeDumper.represent_list)
