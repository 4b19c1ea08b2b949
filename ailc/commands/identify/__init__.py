"""``ailc identify``."""
