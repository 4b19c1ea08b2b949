"""``ailc schema``."""
