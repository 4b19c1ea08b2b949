"""The tool's version (what ``pyproject.toml`` reads, what run folders and resume digests record)."""

__version__ = "0.1.0"
