"""The commands (layer 9): one package per command, each a function that takes typed inputs and
returns a typed, immutable result. The command line (:mod:`ailc.cli`) and the package's front
(:mod:`ailc`) call them. Nothing is imported here."""
