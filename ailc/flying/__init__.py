"""Flying (layer 5): a scenario's plant and controller built (:mod:`.assembly`), the one trial
loop (:mod:`.trial`, :mod:`.continuous`), the one campaign loop (:mod:`.campaign`), where it keeps
its rows (:mod:`.store`), the one result type (:mod:`.results`) and a folder written as a whole
(:mod:`.staging`). Nothing is imported here."""
