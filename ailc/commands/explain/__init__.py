"""``ailc explain``."""
