# The pipsym documentation site: `mkdocs serve` (live) or `mkdocs build --strict` (as CI does).
# Install the tools with `pip install -e ".[docs]"`; see README.md, "The documentation site".
site_name: pipsym
site_description: >-
  Symbolic derivation to numba kernels for the pipe-in-pipe model of a drill string in a VIV riser
repo_name: pipsym
docs_dir: docs
site_dir: site
strict: true
exclude_docs: |
  hooks/
  check_browser.py
  figures/*.nc

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
  palette:
    - scheme: default
      primary: indigo

hooks:
  - docs/hooks/site.py

markdown_extensions:
  - admonition
  - attr_list
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.details
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [".cache/api-src"]
          options:
            extensions:
              - docs/hooks/sphinx_roles.py:SphinxRoles
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            filters: ["!^_"]
            show_if_no_docstring: true
            heading_level: 1
            merge_init_into_class: true
            separate_signature: true
            show_signature_annotations: true
  - mkdocs-jupyter:
      include: ["notebooks/*.ipynb"]
      execute: false
      include_source: true
      ignore_h1_titles: false
      custom_mathjax_url: mathjax-url-set-by-docs-hooks  # replaced per page by docs/hooks/site.py

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - The pipeline: pipeline.md
  - Architecture and contracts: ARCHITECTURE.md
  - The model: model.md
  - Your own model: declare.md
  - Integrators: integrators.md
  - Sweeps: sweeps.md
  - Stability and chaos: stability.md
  - Reproduction:
      - Overview: reproduction.md
      - Report (full run): figures/report.md
  - Benchmarks:
      - Overview: benchmarks/README.md
      # every benchmarks/results/*.md follows, added by docs/hooks/site.py
  - Notebooks:
      - notebooks/index.md
      # every executed notebooks/NN_*.ipynb follows, added by docs/hooks/site.py
  # "API reference" is appended by docs/hooks/site.py from extra.api_reference below.
  - Changelog: changelog.md

extra:
  # One line per documented module: a page api/<module>.md is generated for each.
  api_reference:
    Runtime:
      - pipsym
      - pipsym.kernels
      - pipsym.lanes
      - pipsym.integrate
      - pipsym.integrate.api
      - pipsym.integrate.methods
      - pipsym.integrate.stage_sums
      - pipsym.integrate.tableaus
      - pipsym.integrate.dop853
      - pipsym.integrate.rosenbrock
      - pipsym.integrate.events
      - pipsym.integrate.observers
      - pipsym.integrate.tangent
      - pipsym.integrate.tangent_loop
      - pipsym.integrate.tangent_step
      - pipsym.integrate.tangent_stability
      - pipsym.integrate.driver
      - pipsym.integrate.signatures
      - pipsym.integrate.config
      - pipsym.integrate.raw
      - pipsym.integrate.validate
      - pipsym.result
      - pipsym.plugins
      - pipsym.validation
      - pipsym.params
      - pipsym.analysis
      - pipsym.sweep
      - pipsym.sweep.spec
      - pipsym.sweep.plan
      - pipsym.sweep.point
      - pipsym.sweep.store
      - pipsym.sweep.chunks
      - pipsym.sweep.executors
      - pipsym.sweep.lockstep
      - pipsym.sweep.run
      - pipsym.sweep.cli
      - pipsym.sweep.kernel_ref
      - pipsym.sweep.lock
      - pipsym.sweep.progress
      - pipsym.plots
      - pipsym.cli
      - pipsym.commands
    PIP layer:
      - pipsym.pip
      - pipsym.pip.family
      - pipsym.pip.params
      - pipsym.pip.names
      - pipsym.pip.groups
      - pipsym.pip.tables
      - pipsym.pip.physical
      - pipsym.pip.steps
      - pipsym.pip.states
      - pipsym.pip.measures
      - pipsym.pip.plots
      - pipsym.pip.paper
      - pipsym.pip.paper.figures
      - pipsym.pip.paper.sweeps
      - pipsym.pip.paper.sweep_plots
      - pipsym.pip.paper.chaos_figures
      - pipsym.pip.paper.cases
      - pipsym.pip.paper.claims
      - pipsym.pip.paper.reproduce
    Stability and chaos:
      - pipsym.dynamics
      - pipsym.dynamics.lyapunov
      - pipsym.dynamics.chaos
      - pipsym.dynamics.flow
      - pipsym.dynamics.shooting
      - pipsym.dynamics.periodic
      - pipsym.dynamics.floquet
      - pipsym.dynamics.continuation
      - pipsym.dynamics.special_points
      - pipsym.dynamics.branches
      - pipsym.dynamics.two_trajectory
      - pipsym.dynamics.zero_one
      - pipsym.dynamics.statistics
    Derive (build time):
      - pipsym.derive
      - pipsym.derive.declare
      - pipsym.derive.modelfile
      - pipsym.derive.mechanics
      - pipsym.derive.lagrange
      - pipsym.derive.scaling
      - pipsym.derive.model
      - pipsym.derive.printer
      - pipsym.derive.bodies
      - pipsym.derive.emit
      - pipsym.derive.emit_lanes
      - pipsym.derive.build
      - pipsym.derive.models
      - pipsym.derive.models.pip
      - pipsym.derive.models.variants
