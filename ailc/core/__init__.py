"""The vocabulary (layer 0): errors, units and the number formatter, versions and provenance,
files (atomic, deterministic, size-capped), command-line numbers, what ships with the tool, signals,
progress lines, plants and controllers by name, the schema toolkit and the words of judgement
(findings). Imports nothing of the layers above. Nothing is imported here."""
