site_name: mbs
site_description: >-
  A flexible-multibody dynamics engine in Python: rigid and modally reduced flexible bodies,
  prescribed (reonomic) coordinates and ground motion, numba kernels, browser playback.
docs_dir: docs
# The griffe extension that renders the reStructuredText markup of the docstrings is read by
# mkdocstrings, not published.
exclude_docs: |
  _ext/
hooks:
  - docs/_ext/readme.py
watch:
  - README.md
  - mbs

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Five-minute tour: tour.md
  - Building a model: building-models.md
  - Gallery: gallery.md
  - Theory and reference:
      - Formulation: formulation.md
      - Architecture: architecture.md
      - Analytical rotor on the column: analytic.md
      - Sommerfeld effect: sommerfeld.md
      - Beam finite elements: fem.md
      - Prescribed coordinates and ground motion: seismic.md
      - Wind power generator: wind_turbine.md
      - NREL 5-MW reference turbine: nrel_5mw.md
      - Equilibrium, modes and labels: analysis.md
      - Turbine input files and geometry: io.md
      - Browser viewer: viewer.md
      - Reliability: reliability.md
  - API reference:
      - api/index.md
      - Model and joints: api/model.md
      - Simulation and results: api/simulate.md
      - Prescribed motion and ground motion: api/prescribed.md
      - Flexible bodies and beam elements: api/flexible.md
      - Linearization and energy: api/analysis.md
      - Viewer and scene export: api/viewer.md

theme:
  name: material
  features:
    - navigation.sections
    - navigation.indexes
    - navigation.top
    - toc.integrate
    - content.code.copy
    - search.highlight
  palette:
    - scheme: default
      primary: indigo

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.details
  - pymdownx.highlight
  - pymdownx.superfences
  # The gallery shows the example scripts as they are in the repository.
  - pymdownx.snippets:
      base_path: [.]
      check_paths: true

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            extensions:
              - docs/_ext/rst_markup.py
            # Most docstrings use Google sections (Args:, Attributes:), a few numpy ones
            # (Parameters / ----------): each docstring is parsed in the style it is written in.
            docstring_style: auto
            docstring_options:
              style_order: [google, numpy]
              default: google
              per_style_options:
                # beam_fe documents two parameters per entry ("rhoIy, rhoIz: ...").
                google:
                  warn_unknown_params: false
                  warn_missing_types: false
                numpy:
                  warn_unknown_params: false
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            show_symbol_type_heading: true
            show_symbol_type_toc: true
            show_signature_annotations: true
            separate_signature: true
            signature_crossrefs: false
            merge_init_into_class: true
            members_order: source
            filters: ["!^_"]
            heading_level: 2
