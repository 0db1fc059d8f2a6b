site_name: granflow
site_description: Event-driven simulation of hard granular particles in 2D
docs_dir: docs
site_dir: build/site   # build/ is git-ignored
theme:
  name: readthedocs
nav:
  - Home: index.md
  - User guide:
      - Running and measuring: running.md
      - Studies over a grid: studies.md
      - Reproducing the paper: reproduction.md
      - "The paper's statements checked": paper/checks.md
      - Conventions: conventions.md
      - Writing an observable: observables.md
      - Writing a component: kernels.md
      - Extending granflow: extending.md
      - The event-driven engine: engine.md
      - Run file format: format.md
      - Speed against error: accuracy.md
      - Performance: performance.md
      - Architecture: architecture.md
  - API reference: api.md
markdown_extensions:
  - toc:
      permalink: true
  - admonition
  - pymdownx.superfences
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            heading_level: 2
            members_order: source
            merge_init_into_class: true
            show_signature_annotations: false
            separate_signature: true
            filters: ["!^_"]
            extensions:
              - docs/griffe_attrs.py:AttrsInit
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
exclude_docs: |
  *.py
