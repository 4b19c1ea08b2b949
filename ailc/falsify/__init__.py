"""Falsification (``ailc falsify``): an optimiser's search of an uncertainty box for a case whose
campaign violates the requirements (:mod:`ailc.requirements`), every evaluation a sweep case on
the one runner: the file (:mod:`.spec`) and the search with resume (:mod:`.search`). Nothing is
imported here."""
