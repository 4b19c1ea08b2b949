"""``ailc trim``."""
