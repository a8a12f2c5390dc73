# The documentation site: `pip install -e '.[docs]' && mkdocs build --strict` (CI runs it; the
# gallery's figures are drawn by the build, docs/hooks/gallery.py). The built site/ works from
# the folder, without a network (the offline plugin; no asset from a CDN). The pages' measured figures
# sit between HTML-comment markers that `python docs/figures --write` fills (docs/figures/, not part of
# the site); tests/python/test_doc_figures.py checks them.
site_name: omnismc
site_description: Adaptive sliding-mode control with RBF networks for a three-wheeled omnidirectional robot
# No site_url: the project has no public address yet. The offline plugin needs none.
docs_dir: docs
site_dir: site
use_directory_urls: false
strict: true
exclude_docs: |
  hooks/
  figures/

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
  palette:
    - scheme: default
      toggle:
        icon: material/weather-night
        name: Dark mode
    - scheme: slate
      toggle:
        icon: material/weather-sunny
        name: Light mode
  # System fonts: no font files fetched from a CDN.
  font: false

plugins:
  - search
  - offline
  # The quickstart notebook (docs/quickstart.ipynb, a link to examples/notebooks/quickstart.ipynb,
  # which is committed without outputs) executed by the build: a cell that fails fails the build.
  - mkdocs-jupyter:
      include: ["quickstart.ipynb"]
      execute: true
      allow_errors: false
      include_source: true
      cache: false
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [python]
          options:
            # The compiled module's API is read from its stub, python/omnismc/_core.pyi.
            allow_inspection: false
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            show_symbol_type_heading: true
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            filters: ["!^_"]
            # numpydoc: Parameters, Returns, Raises and Examples render as sections; a parameter's
            # type links to its class. Cross-references in the prose are autorefs,
            # [`Scenario`][omnismc.Scenario]: `mkdocs build --strict` fails on a broken one.
            docstring_style: numpy
            docstring_section_style: table
            signature_crossrefs: true
            merge_init_into_class: true
            show_if_no_docstring: true

hooks:
  - docs/hooks/gallery.py

extra:
  # A Worker shim of the project's own for pages opened from the file system (the search runs in
  # a Worker): with it, the offline plugin adds no script from a CDN.
  polyfills:
    - assets/iframe-worker-local.js

markdown_extensions:
  - admonition
  - attr_list
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.inlinehilite
  - pymdownx.superfences
  - pymdownx.details

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Quickstart notebook: quickstart.ipynb
  - Guide: guide.md
  - The paper reproduced: paper.md
  - Beyond the paper:
      - Variants, sweeps and tuning: beyond.md
      - A learning law that survives large errors: adaptation.md
      - The sliding-mode family compared: compare.md
  - Firmware and the C API: firmware.md
  - From your robot to your firmware: robot-to-firmware.md
  - Robustness of the package: robustness.md
  - Benchmarks: benchmarks.md
  - Architecture: architecture.md
  - Gallery: gallery.md
  - API reference:
      - Overview: reference/index.md
      - omnismc: reference/omnismc.md
      - Results and plant (compiled core): reference/core.md
      - omnismc.plotting: reference/plotting.md
      - Studies, tuning, Monte Carlo: reference/studies.md
      - Files, types, errors: reference/files.md
      - Interop and gymnasium: reference/interop.md
      - Logs, identification, export: reference/robot.md
