"""Sweeps: grids and Monte Carlo of whole campaigns (``ailc sweep``), on the one job runner: the
sweep file (:mod:`.spec`), a case as a job (:mod:`.case`), the driver with resume and retry
(:mod:`.run`). Nothing is imported here: reading a sweep file (``ailc schema``, ``validate``)
loads no campaign machinery."""
