# TEMPORARY shim while tests move to the new layout; removed before commit.
from .plants.facts import ModelParams  # noqa: F401
from .plants.reduced import ReducedPlant, derivatives, uncertainty, uncertainty_table, rk4_sample  # noqa: F401
