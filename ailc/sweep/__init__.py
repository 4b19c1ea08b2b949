"""Sweeps: grids and Monte Carlo of whole campaigns (``ailc sweep``), on the one job runner."""

from .spec import Case, Distribution, PassCriteria, SweepSpec, load_sweep, parse_sweep
from .case import ROW_COLUMNS, case_row, run_case
from .run import SweepProgress, SweepResult, keep_runs, load_plan, run_sweep, start_sweep, write_results

__all__ = ["Case", "Distribution", "PassCriteria", "SweepSpec", "load_sweep", "parse_sweep", "ROW_COLUMNS",
           "case_row", "run_case", "SweepProgress", "SweepResult", "keep_runs", "load_plan", "run_sweep",
           "start_sweep", "write_results"]
