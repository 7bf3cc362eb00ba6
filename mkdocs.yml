# The documentation site: `make docs` (mkdocs build --strict into site/).  Pages of docs/ as
# they are; index, changelog, API reference and gallery index are generated at build time by
# docs/_scripts/hooks.py.  Why MkDocs: see docs/architecture.md "The documentation site".
site_name: airtank
site_description: Compressed-air receiver tanks and the pneumatic systems around them
docs_dir: docs
site_dir: site
strict: true
exclude_docs: |
  _*
  _scripts/
  screenshots/*.py
hooks:
  - docs/_scripts/hooks.py
theme:
  name: material
  features:
    - navigation.sections
    - navigation.indexes
    - content.code.copy
    - search.highlight
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.arithmatex:
      generic: true
# the docstrings' math (arithmatex writes \( \) and \[ \], MathJax's default delimiters)
extra_javascript:
  - https://cdn.jsdelivr.net/npm/mathjax@3/es5/tex-mml-chtml.js
plugins:
  - search
  - mkdocs-jupyter:
      execute: false
      include: ["examples/*.ipynb"]
      include_source: true
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            # the docstrings' conformance is held by tests/test_docstrings.py (a ratchet),
            # not by griffe's parse warnings
            docstring_options:
              warnings: false
            docstring_section_style: table
            show_source: false
            show_signature_annotations: true
            separate_signature: true
            merge_init_into_class: true
            show_if_no_docstring: true
            heading_level: 3
            members_order: source
            filters: ["!^_"]
validation:
  omitted_files: info
  absolute_links: info
  unrecognized_links: warn
  anchors: warn
nav:
  - Home: index.md
  - User guide:
      - Command line: cli.md
      - Case files: cases.md
      - Units: units.md
      - Reproducing the review: reproducing-the-review.md
      - Engine API: engine-api.md
      - Flow components: components.md
      - Vehicles: vehicle.md
      - System simulation: system.md
      - Compressed-air audit: audit.md
  - Validation and benchmarks:
      - Validation: validation.md
      - Benchmarks: benchmarks.md
      - Review equations: seed-equations.md
  - Notebook gallery:
      - examples/index.md
  - API reference:
      - api/index.md
  - Development:
      - Architecture: architecture.md
      - Changelog: changelog.md
