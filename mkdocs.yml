site_name: entromap
site_description: Entropy-gradient cooperative 3-D mapping with simulated robot teams
docs_dir: docs
site_dir: site
theme:
  name: readthedocs
  navigation_depth: 3
strict: true
hooks:
  - docs/hooks/sphinx_roles.py
exclude_docs: |
  hooks/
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
  - fenced_code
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
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            heading_level: 2
            show_if_no_docstring: false
            filters: ["!^_"]
nav:
  - Home: index.md
  - User guide:
      - Missions: guide/missions.md
      - The summary's fields: guide/summary.md
      - Configuration: guide/configuration.md
      - Worlds: guide/worlds.md
      - Compare and sweeps: guide/compare.md
      - Viewing the outputs: guide/viewing.md
      - Interop: guide/interop.md
  - The model:
      - Equations and deviations: model.md
      - The map: map.md
      - Navigation: navigation.md
      - Strategies: strategies.md
  - Reliability: reliability.md
  - Tracing: tracing.md
  - Testing: testing.md
  - Benchmarks: benchmarks.md
  - Results:
      - results/index.md
      - Cooperation where it counts (issue 25): results/cooperation.md
      - Cooperation, more seeds and η as occlusion: results/cooperation_occluded.md
      - Cooperation with views of the camera's frustum: results/cooperation_frustum.md
      - Cooperation with a team that lets itself through the door: results/cooperation_way.md
      - "Cooperation at the default with near refinement, and what η does": results/cooperation_refine.md
      - "Cooperation once teammates leave no range noise behind": results/cooperation_noise_cut.md
      - "Coverage from one door, against its uncoordinated twin": results/cooperation_coverage.md
      - "The paper's measure from one door: half the start entropy": results/cooperation_entropy_lab.md
      - "Where a mission's last percent goes: the top of the mapped volume": results/tail.md
      - "The paper's Fig. 6 mission: entropy over time, and the count cap": results/evidence.md
      - Default strategy, three worlds: results/coordination_information_rate.md
      - Default strategy, four robots: results/coordination_lab_4r_rate.md
      - Default strategy without coordination: results/coordination_lab_rate_u.md
      - Lab with coverage: results/coordination_lab.md
      - Lab, coverage uncoordinated: results/coordination_lab_cu.md
      - Lab, four robots: results/coordination_lab_4r.md
      - Storeroom: results/coordination_storeroom.md
      - Tworooms: results/coordination_tworooms.md
      - information-gain: results/coordination_information_gain.md
      - Three worlds, earlier code: results/coordination.md
      - Navigation sweep: results/navigation_session5.md
      - Navigation, information-rate: results/navigation_information_rate.md
      - Navigation, storeroom 4 robots: results/navigation_storeroom4.md
      - Navigation, unseen worlds: results/navigation_unseen.md
      - Navigation, earlier code: results/navigation.md
      - compare, one robot: results/compare_lab_1r.md
      - compare, two robots: results/compare_lab_2r.md
      - compare, four robots: results/compare_lab_4r.md
      - Team assignment, lab: results/assignment_lab.md
      - Team assignment, tworooms: results/assignment_tworooms.md
      - Team assignment, offices: results/assignment_offices.md
      - Scale, area and team size: results/scale.md
      - Scale, eight robots on a 50 x 30 m floor: results/scale_600s.md
      - Scale, dense look-ups by box columns: results/scale_columns.md
      - Selection time per world, before and after: results/selection.md
      - Selection time over whole missions: results/selection_missions.md
      - Selection once fans leave out unreachable candidates: results/selection_reach.md
      - "Selection over whole missions: walks that skip what cover hides": results/selection_skip.md
      - "Selection over whole missions: the robot's choice apart from the replay": results/selection_choice.md
      - "Selection over whole missions: searches that find nothing, in fewer calls": results/selection_parts.md
      - "The free volume a team can observe at all: rays that return": results/reachable.md
      - A sweep of 100 lab missions: results/sweep_lab_100.md
      - Sixteen robots on floor: results/floor_16r.md
      - Planning, one field for near and far goals: results/planning.md
      - Command-line start-up: results/cli.md
      - Progress ETA: results/eta.md
  - API reference:
      - The map: api/map.md
      - Sensing: api/sensing.md
      - Viewpoint selection: api/explore.md
      - Navigation: api/navigation.md
      - The robot and the team: api/team.md
      - Files: api/io.md
      - The simulated lab: api/labsim.md
      - Missions and sweeps: api/mission.md
  - Changelog: changelog.md
