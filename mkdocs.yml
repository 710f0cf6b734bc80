# The documentation site: `make docs` builds it into site/ in strict mode (a broken link or
# reference fails the build); the API reference is generated from the docstrings.
site_name: tetherlift
site_description: Formation planning, tension estimation and control for multirotor teams carrying a cable-suspended payload of unknown mass and cable lengths
docs_dir: docs
site_dir: site
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
nav:
  - Home: index.md
  - Guide:
      - Logs and replay: logs.md
      - Layout: layout.md
      - The simulator: simulator.md
      - The flight stack: flight-stack.md
      - The planner and the scenarios: planner.md
      - Your own planner or controller: plugins.md
      - Campaigns, faults and bad input: campaigns.md
      - Vehicles over MAVLink: vehicles.md
      - Speed: speed.md
  - Results:
      - results/index.md
      - The built-in missions: results/builtins.md
      - Planners and controllers compared: results/compare.md
      - Faults and team classes: results/faults.md
      - 1,000 random missions: results/random.md
      - Field teams in wind: results/wind.md
      - Rigid payloads kept level: results/rigid.md
      - Speed: results/speed.md
      - A learned correction: results/learning.md
      - "Fig. 4: c and the team term's range": results/fig4.md
      - "The lab transport's timing": results/experiment.md
      - Over MAVLink and in simulation: results/link.md
  - API reference:
      - reference/index.md
      - Simulator: reference/simulator.md
      - Estimation and control: reference/control.md
      - Planning: reference/planning.md
      - The loop and its contracts: reference/loop.md
      - Scenarios: reference/scenarios.md
      - Studies and analysis: reference/studies.md
      - Vehicles over MAVLink: reference/vehicles.md
markdown_extensions:
  - tables
  - admonition
  - toc:
      permalink: true
  - pymdownx.superfences
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_source: false
            members_order: source
            show_root_heading: true
            heading_level: 2
            show_signature_annotations: true
            separate_signature: true
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
