"""Batches of campaigns (layer 8): the one job runner and its engines (:mod:`.runner`: inline, a
local process pool, Dask), sweep files expanded into cases (:mod:`.cases`), a case as a job
(:mod:`.case`), a sweep's driver with resume (:mod:`.sweep`), the baselines' default designs
(:mod:`.designs`, :mod:`.controllers`), the budgeted optimiser (:mod:`.optimise`) and Sobol'
designs (:mod:`.sensitivity`). Nothing is imported here."""
