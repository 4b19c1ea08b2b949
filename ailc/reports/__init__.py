"""The one report toolkit (layer 7): Markdown helpers (:mod:`.markdown`), the figure style, saving,
registry and shared plots (:mod:`.figures`), the run report (:mod:`.run`) with its requirements
section (:mod:`.requirements`), and the one run-folder writer (:mod:`.runfolder`). Each command's
own document lives in its package (:mod:`ailc.commands`). Nothing is imported here."""
