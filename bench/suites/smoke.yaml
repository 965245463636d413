# Tiny end-to-end suite for CI: one short rendered PETS clip, default pipeline, plus
# the truth-fed oracle run (upper bound of the event layer).
name: smoke
description: one 12-second pets-s1 clip through generate, run and score
scenarios: [pets-s1]
seeds: [0]
duration: 12
cameras: [cam3]  # the paper's camera (the pipeline's default); PETS scenes have cam1-cam4
variants:
  - {name: default}
pipelines:
  - {name: default}
  - {name: oracle, from_truth: true}
