"""``ailc margins``."""
