# Build with: pip install ".[docs]" && mkdocs build -f docs/mkdocs.yml
site_name: nfdi
site_description: Neuro-fuzzy dynamic-inversion adaptive control for URDF robot arms
docs_dir: src
site_dir: ../build/site
theme:
  name: material
nav:
  - Home: index.md
  - Quick start: quickstart.md
  - Your own arm: own-arm.md
  - Theory: theory.md
  - Command line: cli.md
  - Reproduction results: results.md
  - Architecture: architecture.md
