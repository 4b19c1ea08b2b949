"""``ailc init``."""
