"""``ailc diff``."""
