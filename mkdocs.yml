site_name: osmag-wifi
site_description: WiFi tag specification, validator and localization toolchain for osmAG indoor maps edited in JOSM
repo_name: osmag-wifi
docs_dir: docs
strict: true
exclude_docs: |
  *.py

theme:
  name: material
  features:
    - navigation.sections
    - navigation.indexes
    - content.code.copy

nav:
  - Home: index.md
  - User guide:
      - 1. The map - validate and normalize: guide/map.md
      - 2. A real building, finding by finding: guide/real-building.md
      - 3. JOSM: guide/josm.md
      - 4. Importing a survey: guide/survey.md
      - 5. The model and the access points: guide/aps.md
      - 6. Without known APs - self-calibration: guide/selfcal.md
      - 7. Localizing a robot: guide/localize.md
      - 8. Tracking a moving robot: guide/track.md
      - 9. Looking at maps: guide/plot.md
  - Results: results.md
  - Design:
      - The localizer, the walls and the sweep: design/localizer.md
      - Lossless files and JOSM's conventions: design/files.md
      - Tracking on the osmAG: design/tracking.md
      - Kinds of wall: design/wall-kinds.md
  - Reference:
      - Commands: reference/cli.md
      - Validation rules: reference/rules.md
      - Tag specification: spec.md
      - Python API: reference/api.md

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

markdown_extensions:
  - toc:
      permalink: true
  - tables
  - admonition
  - pymdownx.superfences
  - pymdownx.highlight

plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: false
            show_root_toc_entry: false
            heading_level: 3
            members_order: source
            filters: ["!^_"]
