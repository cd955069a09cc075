# Optional: `pip install mkdocs && mkdocs serve` renders docs/ as a site. The pages are plain
# Markdown and read the same on a repository browser.
site_name: aerograsp
docs_dir: docs
nav:
  - Home: index.md
  - Reference:
      - Conventions: conventions.md
      - Scenario format: scenario-format.md
      - Files: files.md
      - Command line: cli.md
      - Installation: install.md
  - Topics:
      - Planning: planning.md
      - Simulation: simulation.md
      - Missions: missions.md
      - Re-planning: replanning.md
      - Sweeps: sweeps.md
      - Flying: flying.md
      - ArduPilot: flying-ardupilot.md
      - PX4: flying-px4.md
      - Flight envelope: flight-envelope.md
      - Transfers: transfers.md
      - Robustness: robustness.md
      - Benchmarks: benchmarks.md
      - Testing: testing.md
      - Paper erratum: erratum.md
