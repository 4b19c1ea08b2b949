"""The scenario (layer 4): the file read and validated into a typed :class:`~ailc.scenario.file.Scenario`
(:mod:`.file`) and its parts: the reference trajectory (:mod:`.reference`), the time settings
(:mod:`.timemode`), the requirements in signal temporal logic (:mod:`.requirements`, :mod:`.stl`),
and a plant's reduced twin (:mod:`.twin`). Nothing is imported here."""
