"""``ailc sweep``."""
