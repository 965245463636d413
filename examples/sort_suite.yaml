# The worked example of the README section "Scoring your method in a suite": vigil's
# built-in pipeline and the example SORT tracker (examples/sort_tracker, a user's
# method run as an external command) on the same pets-s1 clip, side by side.
#   .venv/bin/vigil bench examples/sort_suite.yaml --out out/sort
# External methods run in this file's directory, so `-m sort_tracker` finds the package.
name: sort-example
description: pets-s1 (30 s) through vigil's pipeline and the example SORT tracker
scenarios: [pets-s1]
seeds: [0]
duration: 30
pipelines:
  - {name: vigil}
  - {name: sort, command: "{python} -m sort_tracker {dataset} {out}", timeout: 900}
