"""Judging (layer 6): the one verdict engine (:mod:`.verdicts`: ``diagnose`` and its checks) and
the warnings before a flight (:mod:`.advice`). Nothing is imported here."""
