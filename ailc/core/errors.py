"""Exceptions that the command line turns into one-line messages."""

__all__ = ["AILCError", "ScenarioError"]


class AILCError(Exception):
    """A user-facing error: the command line prints ``str(err)`` and exits 2."""


class ScenarioError(AILCError):
    """A scenario (or profile) value is missing, unknown, of the wrong type or out of range.

    ``str(err)`` reads ``FILE: KEY.PATH: message``, e.g.
    ``scenarios/x.yaml: controller.c1: must be > 0, got -3``.
    """

    def __init__(self, key: str, message: str, source: str | None = "<scenario>"):
        self.key = key
        self.message = message
        self.source = source
        super().__init__(self._text())

    def _text(self) -> str:
        key = self.key if len(self.key) <= 80 else self.key[:80] + "..."  # (a key may be any string)
        where = f"{self.source}: {key}: " if self.key else f"{self.source}: "
        return where + self.message

    def with_source(self, source: str | None) -> "ScenarioError":
        """Return the same error attributed to ``source`` (a file name)."""
        return ScenarioError(self.key, self.message, source)
