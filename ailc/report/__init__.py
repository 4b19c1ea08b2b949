"""The one report toolkit: Markdown helpers (:mod:`.markdown`), the figure style, saving,
registry and shared plots (:mod:`.figures`), and one thin document module per command,
rendered from a typed result or a saved summary: the run report (:mod:`.run`) and the
comparison (:mod:`.compare`)."""
