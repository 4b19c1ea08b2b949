# `pre-commit install` once (CONTRIBUTING.md); then every commit runs these on what it changes.
# Every hook is local and runs the tool of the active environment (language: system): nothing is
# downloaded, and the versions are the venv's. `pre-commit run --all-files` runs them on the tree.
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check --fix
        entry: ruff check --fix --force-exclude
        language: system
        types_or: [python, pyi]
        require_serial: true
      - id: ruff-format
        name: ruff format
        entry: ruff format --force-exclude
        language: system
        types_or: [python, pyi]
        require_serial: true
      # mypy reads the whole of both packages (it needs the imports across files), not only the
      # files a commit changes
      - id: mypy
        name: mypy ailc jsbsim_bridge
        entry: mypy ailc jsbsim_bridge
        language: system
        types_or: [python, pyi]
        files: ^(ailc|jsbsim_bridge)/
        pass_filenames: false
        require_serial: true
