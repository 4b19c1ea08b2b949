"""``ailc baselines``."""
