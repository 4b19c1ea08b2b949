"""``ailc compare``."""
