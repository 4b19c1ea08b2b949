"""``ailc falsify``: an optimiser's search of an uncertainty box for a case whose campaign violates
the requirements (:mod:`ailc.scenario.requirements`), every evaluation a sweep case on the one
runner: the file (:mod:`.spec`), the search with resume (:mod:`.search`) and its report
(:mod:`.report`)."""
