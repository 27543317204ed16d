site_name: hydrosleigh
site_description: The hydrodynamic Chaplygin sleigh with circulation
docs_dir: docs
strict: true

theme:
  name: material
  features:
    - content.code.copy
    - navigation.sections

nav:
  - Home: index.md
  - Tutorial: tutorial.md
  - Gallery: gallery.md
  - Theory: theory.md
  - The fluid: fluid.md
  - Swimming and steering: swimming.md
  - Vortices: vortices.md
  - User guide: guide.md
  - Command line:
      - Overview: cli.md
      - reproduce: commands/reproduce.md
      - simulate: commands/simulate.md
      - analyze: commands/analyze.md
      - added-mass: commands/added-mass.md
      - flow: commands/flow.md
      - animate: commands/animate.md
      - explore: commands/explore.md
      - ensemble: commands/ensemble.md
      - sweep: commands/sweep.md
      - swim: commands/swim.md
      - atlas: commands/atlas.md
      - cite: commands/cite.md
  - Explore: explore.md
  - Sweeps and atlas: sweeps.md
  - API: api.md
  - Errata: errata.md

markdown_extensions:
  - admonition
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.highlight
  - pymdownx.superfences

# MathJax is loaded by the reader's browser; building the site needs no network.
extra_javascript:
  - https://cdn.jsdelivr.net/npm/mathjax@3/es5/tex-mml-chtml.js

plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            members_order: source
