# The documentation site: `pip install -e '.[docs]'`, then `mkdocs serve` (or
# `mkdocs build --strict`, as tests/test_docs.py does). It builds offline: no plugin fetches
# anything (material's social and privacy plugins are not used), and the theme asks for no web
# fonts, so the built site reads offline too.
site_name: ailc-validate
site_description: >-
  Flight validation of an adaptive iterative learning flight-path controller (Zhang, Tian, Yan
  2022) on its reduced model and on JSBSim
docs_dir: docs
# the griffe extension below is code for the build, not a page
exclude_docs: |
  *.py

nav:
  - Home: index.md
  - What we found: findings.md
  - Using it: usage.md
  - From Python: python.md
  - The JSBSim plant: jsbsim.md
  - Scenario files: scenarios.md
  - Speed: speed.md
  - Layout: layout.md
  - Design notes: DESIGN.md
  - API reference:
      - reference/index.md
      - core: reference/core.md
      - kernels: reference/kernels.md
      - plants: reference/plants.md
      - controllers: reference/controllers.md
      - scenario: reference/scenario.md
      - flying: reference/flying.md
      - judging: reference/judging.md
      - reports: reference/reports.md
      - batch: reference/batch.md
      - commands: reference/commands.md
      - cli: reference/cli.md
      - jsbsim_bridge: reference/jsbsim_bridge.md

# strict builds fail on a broken link, and on a link to a heading that is not there
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

theme:
  name: material
  font: false
  features:
    - navigation.sections
    - navigation.top
    - toc.follow
    - search.highlight
    - content.code.copy

markdown_extensions:
  - tables
  - admonition
  - attr_list
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
  # scenarios.md is scenarios/README.md, included as it is
  - pymdownx.snippets:
      base_path: [!relative $config_dir]
      check_paths: true

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          # Read from the source (griffe's static analysis), never imported: no numba, no jsbsim
          # and no import-time work at build time, and a module whose imports do not resolve yet
          # is still documented.
          #
          # The commands: reference/commands.md names each command's package with a `:::` line
          # (a module named there that does not exist fails the build); a new command adds its
          # line there and builds with `mkdocs build --strict`. The layer pages (`::: ailc.core`
          # etc.) show their folder's modules by themselves (show_submodules).
          options:
            allow_inspection: false
            extensions:
              - docs/sphinx_roles.py:SphinxRoles
            docstring_style: sphinx
            filters: public
            members_order: source
            show_submodules: true
            show_root_heading: true
            show_root_full_path: true
            heading_level: 2
            show_source: false
            merge_init_into_class: true
            separate_signature: false
            show_signature_annotations: true
            signature_crossrefs: true
            show_symbol_type_heading: true
            show_symbol_type_toc: true
