# Preview: pip install ".[docs]" && mkdocs serve -f docs/mkdocs.yml
# Build:   mkdocs build --strict -f docs/mkdocs.yml   (CI does this, see .ci/run)
# The site needs nothing from the network: KaTeX is vendored under src/assets/katex and the
# theme uses the system fonts (font: false).
site_name: nfdi
site_description: Neuro-fuzzy dynamic-inversion adaptive control for URDF robot arms
docs_dir: src
site_dir: ../build/site
theme:
  name: material
  font: false
  features:
    - content.code.copy
    - toc.integrate   # the page's contents in the left sidebar: a wider content column
extra:
  generator: false
nav:
  - Home: index.md
  - Quick start: quickstart.md
  - Your own arm: own-arm.md
  - Your own controller: controller.md
  - The C++ step: deploy.md
  - Running nfdi on a real arm: real-arm.md
  - Theory: theory.md
  - Command line: cli.md
  - Reproducing the paper: paper.md
  - Reproduction results: results.md
  - Benchmark leaderboard: leaderboard.md
  - Architecture: architecture.md
  - API reference:
      - api/index.md
      - nfdi: api/nfdi.md
      - nfdi.robot: api/robot.md
      - nfdi.fuzzy: api/fuzzy.md
      - nfdi.control: api/control.md
      - nfdi.control.baselines: api/baselines.md
      - nfdi.sim: api/sim.md
      - nfdi.study: api/study.md
      - nfdi.bench: api/bench.md
      - nfdi.deploy: api/deploy.md
      - nfdi.viz: api/viz.md
not_in_nav: |
  assets/katex/README.md
plugins:
  - search
  - autorefs
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [..]
          options:
            extensions:
              - griffe_nfdi.py:NfdiDocstrings
            docstring_style: google
            docstring_section_style: table
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            show_submodules: false
            show_signature_annotations: true
            separate_signature: true
            signature_crossrefs: true
            merge_init_into_class: true
            members_order: source
            heading_level: 1
            show_symbol_type_heading: true
            show_symbol_type_toc: true
            summary:
              attributes: true
              functions: true
              classes: true
              modules: false
markdown_extensions:
  - admonition
  - attr_list
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.details
  - pymdownx.superfences
  - pymdownx.arithmatex:
      generic: true
extra_css:
  - assets/katex/katex.min.css
  - stylesheets/nfdi.css
extra_javascript:
  - assets/katex/katex.min.js
  - assets/katex/contrib/auto-render.min.js
  - javascripts/katex.js

# A link to a missing page or heading anchor fails the --strict build (mkdocs' default for
# anchors is "info", which let a renamed theory.md heading leave a dead link).
validation:
  links:
    anchors: warn
